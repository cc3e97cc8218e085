// Replays fuzz corpus files through the parsers (CTest runs one file a test, under a TIMEOUT).
// Usage: fuzz_replay KIND FILE...   KIND: matrix_market | tensor_force | model_config
// Passes when every file gives a model or an ssmkit::Error with a message; any other exception
// fails (a crash or a hang fails the test by itself).
#include "fuzz_inputs.hpp"

#include <ssmkit/core/error.hpp>

#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <iterator>

int main(int argc, char** argv) {
  const auto kind = argc >= 2 ? ssmkit::fuzz::kind_named(argv[1]) : std::nullopt;
  if (!kind || argc < 3) {
    std::cerr << "usage: fuzz_replay matrix_market|tensor_force|model_config FILE...\n";
    return 2;
  }
  int failures = 0;
  for (int a = 2; a < argc; ++a) {
    std::ifstream in(argv[a], std::ios::binary);
    if (!in) {
      std::cerr << argv[a] << ": cannot read\n";
      ++failures;
      continue;
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      ssmkit::fuzz::parse(*kind, bytes);
      std::cout << argv[a] << ": model\n";
    } catch (const ssmkit::Error& e) {
      if (std::strlen(e.what()) == 0) {
        std::cerr << argv[a] << ": ssmkit::Error without a message\n";
        ++failures;
      } else {
        std::cout << argv[a] << ": error: " << e.what() << '\n';
      }
    } catch (const std::exception& e) {
      std::cerr << argv[a] << ": escaped a non-ssmkit exception: " << e.what() << '\n';
      ++failures;
    } catch (...) {
      std::cerr << argv[a] << ": escaped an unknown exception\n";
      ++failures;
    }
  }
  return failures == 0 ? 0 : 1;
}
