// What a 2-D SSM of a lightly damped mode says about the structure, from the reduced dynamics
// and the SSM's output rows alone, no full-model computation (docs/ARCHITECTURE.md, Reduced dynamics):
//  - the normal-form coefficients of q' = lambda q + sum_k gamma_k q^{k+1} conj(q)^k (+ eps f e^{i Omega t}),
//    truncated at an order, for the polar-form backbone and forced response (polar_dynamics.hpp);
//  - the output amplitude max_t |y(t)| on the SSM at q = rho e^{i theta}:
//      y = sum_m Y_m rho^{|m|} e^{i (m_1 - m_2) theta}      (Y = H w, o x |set|)
//    and on a forced periodic orbit theta = Omega t + psi, plus eps sum_k (Y1_k e^{i k Omega t} + c.c.).
#pragma once

#include <ssmkit/ssm/mechanical_ssm.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <complex>
#include <vector>

namespace ssmkit::ssm {

/// lambda and gamma_1..gamma_K (2K + 1 <= order) of the q equation of a 2-D normal-form SSM.
/// Throws ssmkit::Error unless the SSM is 2-D, of a complex pair, in normal form.
struct NormalFormCoefficients {
  std::complex<double> lambda;
  std::vector<std::complex<double>> gamma;
};
NormalFormCoefficients normal_form_coefficients(const MechanicalSsm& ssm, int order = 0);

/// One output row of the SSM: Y_m = h^T w_m (h a row of H), and of a forced part.
Eigen::RowVectorXcd output_coefficients(const MechanicalSsm& ssm, const Eigen::SparseMatrix<double>& H, int row);
Eigen::RowVectorXcd output_coefficients(const ForcedPart& part, const Eigen::SparseMatrix<double>& H, int row);

/// max over theta of |y(rho e^{i theta}, rho e^{-i theta})|, truncated at order (0: all); 2-D SSMs.
double backbone_amplitude(const MechanicalSsm& ssm, const Eigen::RowVectorXcd& Y, double rho, int order = 0);

/// max over one period of |y(t)| on the forced orbit q = rho e^{i (Omega t + psi)}: the autonomous
/// rows Y truncated at order, plus eps sum_k (Y1_k e^{i k Omega t} + c.c.) of the forced part.
double orbit_amplitude(const MechanicalSsm& ssm, const Eigen::RowVectorXcd& Y, const ForcedPart& part,
                       const Eigen::RowVectorXcd& Y1, double rho, double psi, int order = 0);

/// The initial state (x, v) at t = 0 of that forced orbit (displacements and velocities, real).
void orbit_state(const MechanicalSsm& ssm, const ForcedPart& part, double rho, double psi, int order,
                 Eigen::VectorXd& x, Eigen::VectorXd& v);

}  // namespace ssmkit::ssm
