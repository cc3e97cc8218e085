#include "ssm_setup.hpp"

#include <ssmkit/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>

namespace ssmkit::cli {

int index_of_name(const std::vector<std::string>& names, const std::string& name, const std::string& key, const std::string& what) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(key, name.empty() ? "(empty)" : name, "the name of " + what + " of the model: one of {" + list + "}");
  }
  return static_cast<int>(it - names.begin());
}

ssm::MechanicalSpectrumOptions spectrum_options(const ModelSource& model, int count) {
  ssm::MechanicalSpectrumOptions so;
  so.count = static_cast<int>(std::min<Eigen::Index>(count, model.system().dof() - 1));
  if (model.damping_type() == fem::DampingType::rayleigh) so.rayleigh = ssm::RayleighDamping{model.rayleigh_alpha(), model.rayleigh_beta()};
  return so;
}

ssm::MechanicalSpectrum compute_spectrum(const ModelSource& model, const ssm::MechanicalSpectrumOptions& options, const Progress& say) {
  say(fmt::format("computing the {} slowest modes (shift-invert Lanczos{})", options.count,
                  model.strain_operator().rows() ? ", K in strain form" : ""));
  return ssm::mechanical_spectrum(model.system(), options, model.strain_operator());
}

void cover_spectrum(const ModelSource& model, ssm::MechanicalSpectrumOptions& options, ssm::MechanicalSpectrum& spectrum,
                    int order, double fastest_master, const Progress& say) {
  const double cover = order * fastest_master * 1.1;
  if (spectrum.frequencies(spectrum.mode_count() - 1) >= cover) return;
  options.cover_frequency = cover;
  options.max_count = static_cast<int>(std::min<Eigen::Index>(400, model.system().dof() - 1));
  say(fmt::format("order {} reaches {:.6g} rad/s: computing modes up to there for the outer resonance check", order, cover));
  spectrum = ssm::mechanical_spectrum(model.system(), options, model.strain_operator());
}

ssm::StrainForm strain_form(const ModelSource& model) {
  ssm::StrainForm strain;
  // The slow bending components of a fine beam keep their digits only in strain form (cond K ~ N^4).
  if (model.strain_operator().rows() > 0 && (model.damping_type() == fem::DampingType::rayleigh || model.damping_type() == fem::DampingType::none)) {
    strain.B = model.strain_operator();
    if (model.damping_type() == fem::DampingType::rayleigh) {
      strain.alpha = model.rayleigh_alpha();
      strain.beta = model.rayleigh_beta();
    }
  }
  return strain;
}

}  // namespace ssmkit::cli
