// libFuzzer entry for one input kind (SSMKIT_FUZZ_KIND, set per target in CMakeLists.txt).
// An ssmkit::Error is the expected answer to a bad input; anything escaping is reported.
#include "fuzz_inputs.hpp"

#include <ssmkit/core/error.hpp>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    ssmkit::fuzz::parse(ssmkit::fuzz::Kind::SSMKIT_FUZZ_KIND, {reinterpret_cast<const char*>(data), size});
  } catch (const ssmkit::Error&) {
  }
  return 0;
}
