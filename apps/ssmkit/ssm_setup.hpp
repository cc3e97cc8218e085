// The stages `ssmkit ssm` and `ssmkit control` share before their own work: the slow spectrum of
// the model (grown to cover the frequencies an SSM of a given order reaches, for the outer
// resonance check), the strain form of K and C where the model has one, names of outputs and
// actuators.
#pragma once

#include "model_source.hpp"

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <functional>
#include <string>
#include <vector>

namespace ssmkit::cli {

using Progress = std::function<void(const std::string&)>;

/// The index of `name` in `names`, or an ssmkit::Error naming `key` and listing the names.
int index_of_name(const std::vector<std::string>& names, const std::string& name, const std::string& key, const std::string& what);

/// `count` modes (at most N - 1) with the model's Rayleigh damping (when it has it), one progress line.
ssm::MechanicalSpectrumOptions spectrum_options(const ModelSource& model, int count);
ssm::MechanicalSpectrum compute_spectrum(const ModelSource& model, const ssm::MechanicalSpectrumOptions& options, const Progress& say);

/// Recomputes `spectrum` with modes up to 1.1 x order x fastest_master rad/s when it stops short
/// (the outer resonance check of an order-`order` SSM needs them); options.cover_frequency is set.
void cover_spectrum(const ModelSource& model, ssm::MechanicalSpectrumOptions& options, ssm::MechanicalSpectrum& spectrum,
                    int order, double fastest_master, const Progress& say);

/// K = B^T B and C = alpha M + beta K through the model's strain operator (Rayleigh or no damping);
/// disabled (empty B) otherwise.
ssm::StrainForm strain_form(const ModelSource& model);

}  // namespace ssmkit::cli
