#include "model_source.hpp"

#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model_config.hpp>

namespace ssmkit::cli {

ModelSource::ModelSource(const std::string& text, const std::string& path, const std::vector<std::string>& overrides,
                         const fem::BuildOptions& build) {
  const auto start = Clock::now();
  if (fem::is_user_model_config(fem::apply_config_overrides(text, path, overrides))) {
    user_.emplace(fem::load_user_model(fem::parse_user_model_config(text, path, overrides)));
  } else {
    built_.emplace(fem::build_model(fem::parse_model_config(text, path, overrides), build));
  }
  seconds_ = seconds_since(start);
}

std::string ModelSource::description() const {
  if (built_) return built_->config.element + (built_->config.element == "von_karman_plate" ? " [" + built_->config.element_variant + "]" : "");
  const auto& c = user_->config;
  std::string files = c.mass + ", " + c.stiffness;
  if (c.damping.type == "matrix") files += ", " + c.damping.file;
  files += c.force.empty() ? " (linear)" : ", " + c.force;
  return "a user's model: " + files;
}

}  // namespace ssmkit::cli
