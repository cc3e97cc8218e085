// The resonance check of the large-scale SSM: every shift Lambda_m = sum_j m_j lambda_j the
// expansion to a given order solves at, against every eigenvalue of the computed spectrum.
#pragma once

#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/spectrum.hpp>

#include <string>
#include <vector>

namespace ssmkit::ssm {

/// The outer and inner (near-)resonances of the master set up to `order` against every eigenvalue
/// of `spectrum` (inner: other master eigenvalues, reported but kept in R in normal form; outer:
/// the others). The spectrum must cover |lambda| <= order * max |lambda_master| (>= |Lambda_m|) to make
/// the outer check complete (MechanicalSpectrum::covered_frequency); `complete` in the result says whether it does.
struct MechanicalResonanceReport {
  ResonanceReport outer;
  std::vector<ResonanceItem> inner;  ///< near-resonances Lambda_m ~ lambda_j with j a master (kept in R)
  bool complete = false;             ///< the computed spectrum covers the frequencies the order reaches
  double covered_frequency = 0, needed_frequency = 0;
  [[nodiscard]] std::string summary() const;
};
MechanicalResonanceReport check_mechanical_resonance(const MechanicalSpectrum& spectrum, const std::vector<int>& master,
                                                     int order, const ResonanceOptions& options = {});

}  // namespace ssmkit::ssm
