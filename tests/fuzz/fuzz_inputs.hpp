// The three text inputs ssmkit reads, as functions of raw bytes. The libFuzzer targets and the
// corpus replay (replay.cpp) both call parse(), so the suite replays exactly what was fuzzed.
#pragma once

#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/model_io.hpp>
#include <ssmkit/fem/user_model.hpp>

#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace ssmkit::fuzz {

enum class Kind { matrix_market, tensor_force, model_config };

/// The kind named as the corpus folder (tests/fuzz/corpus/<name>/), or none.
inline std::optional<Kind> kind_named(std::string_view name) {
  if (name == "matrix_market") return Kind::matrix_market;
  if (name == "tensor_force") return Kind::tensor_force;
  if (name == "model_config") return Kind::model_config;
  return std::nullopt;
}

/// YAML comment lines "#set key=value" of a model input, applied as --set overrides (at most 4),
/// so the fuzzer reaches the override path while the text stays the same YAML document.
inline std::vector<std::string> overrides_in(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; out.size() < 4 && std::getline(in, line);)
    if (line.rfind("#set ", 0) == 0) out.push_back(line.substr(5));
  return out;
}

/// Parses one input with the library's own defaults. Returns for a valid model, throws
/// ssmkit::Error for a bad one; any other exception, a crash or a hang is a bug.
inline void parse(Kind kind, std::string_view bytes) {
  const std::string text(bytes);
  switch (kind) {
    case Kind::matrix_market: {
      std::istringstream vector_in(text);  // the load reader (array or one-column coordinate) first
      try {
        (void)fem::read_matrix_market_vector(vector_in, "fuzz.mtx");
      } catch (const Error&) {
      }
      std::istringstream in(text);
      (void)fem::read_matrix_market(in, "fuzz.mtx");
      break;
    }
    case Kind::tensor_force: {
      std::istringstream in(text);
      (void)fem::read_tensor_force(in, "fuzz.coo");
      break;
    }
    case Kind::model_config: {  // a built model's config, or a user's model (model: files, not opened), as the commands read it
      const fem::ConfigTree config = fem::parse_config(text, "fuzz.yaml", overrides_in(text));
      if (config.is_user_model())
        (void)fem::read_user_model_config(config);
      else
        (void)fem::read_model_config(config);
      break;
    }
  }
}

}  // namespace ssmkit::fuzz
