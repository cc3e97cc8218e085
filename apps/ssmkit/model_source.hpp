// The model a command's config describes: one fem builds (element: ..., model_config.hpp) or a
// user's model given by files (a top-level model: map, user_model.hpp). Commands work on
// system(); outputs that need a mesh (VTU) ask mesh_model() and are skipped, with a line saying
// so, for a user's model.
#pragma once

#include <ssmkit/core/mechanical_system.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/fem/user_model.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ssmkit::cli {

class ModelSource {
 public:
  /// Builds the model of a config (read once, overrides applied: fem::load_config) or reads a
  /// user's model's files. Throws ssmkit::Error naming the file, line and key.
  explicit ModelSource(const fem::ConfigTree& config, const fem::BuildOptions& build = {});

  const MechanicalSystem& system() const { return built_ ? built_->system : user_->system; }
  /// The built model (mesh, DOF map), or null for a user's model.
  const fem::FemModel* mesh_model() const { return built_ ? &*built_ : nullptr; }
  bool is_user_model() const { return user_.has_value(); }
  /// The element fem built, or "user_model".
  std::string element() const { return built_ ? built_->config.element : "user_model"; }
  /// Seconds to assemble (built) or read the files (user).
  double setup_seconds() const { return seconds_; }
  /// "von_karman_beam (N free DOF)" or "user model M.mtx, K.mtx, ..." for progress lines.
  std::string description() const;

 private:
  std::optional<fem::FemModel> built_;
  std::optional<fem::UserModel> user_;
  double seconds_ = 0;
};

}  // namespace ssmkit::cli
