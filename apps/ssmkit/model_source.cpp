#include "model_source.hpp"

#include <ssmkit/core/timing.hpp>
#include <ssmkit/fem/model_config.hpp>

namespace ssmkit::cli {

ModelSource::ModelSource(const fem::ConfigTree& config, const fem::BuildOptions& build) {
  const auto start = Clock::now();
  if (config.is_user_model()) {
    user_.emplace(fem::load_user_model(fem::read_user_model_config(config)));
  } else {
    built_.emplace(fem::build_model(fem::read_model_config(config), build));
  }
  seconds_ = seconds_since(start);
}

std::string ModelSource::description() const {
  if (built_) return built_->config.element + (built_->config.element == "von_karman_plate" ? " [" + built_->config.element_variant + "]" : "");
  const auto& c = user_->config;
  std::string files = c.mass + ", " + c.stiffness;
  if (c.damping.type == fem::DampingType::matrix) files += ", " + c.damping.file;
  files += c.force.empty() ? " (linear)" : ", " + c.force;
  return "a user's model: " + files;
}

}  // namespace ssmkit::cli
