// Private: the shifts the SSM recursion solves at, against the eigenvalues of a spectrum, written
// once for the dense report (check_nonresonance, spectrum.hpp) and the large-scale one
// (check_mechanical_resonance, mechanical_resonance.hpp): every m with 2 <= |m| <= order at h = 0,
// and every m with |m| <= order at 0 < |h| <= max_harmonic, s = Lambda_m + i h Omega, in the order
// of the multi-index set, h ascending, the targets in the order given.
#pragma once

#include <ssmkit/core/multi_index_set.hpp>

#include <Eigen/Core>

#include <complex>
#include <cstdlib>
#include <span>
#include <vector>

namespace ssmkit::ssm::detail {

/// visit(m, |m|, h, s, l, lambda_l, |s - lambda_l| / |lambda_l|) for every shift and every target
/// eigenvalue index l; master_lambda holds the master eigenvalues in the order of m's entries.
template <class Visit>
void scan_resonances(const Eigen::VectorXcd& master_lambda, int order, int max_harmonic, double omega,
                     const Eigen::VectorXcd& eigenvalues, std::span<const int> targets, Visit&& visit) {
  using cd = std::complex<double>;
  const int d = static_cast<int>(master_lambda.size());
  const MultiIndexSet set(d, order);
  for (Eigen::Index i = 0; i < set.size(); ++i) {
    const std::vector<int> m = set.multi_index(i);
    const int k = set.order(i);
    cd lam = 0;
    for (int j = 0; j < d; ++j) lam += static_cast<double>(m[static_cast<std::size_t>(j)]) * master_lambda(j);
    for (int h = -max_harmonic; h <= max_harmonic; ++h) {
      if (k < 2 && h == 0) continue;  // the linear part: no cohomological equation
      const cd s = lam + cd(0.0, h * omega);
      for (const int l : targets) {
        const cd target = eigenvalues(l);
        visit(m, k, h, s, l, target, std::abs(s - target) / std::abs(target));
      }
    }
  }
}

}  // namespace ssmkit::ssm::detail
