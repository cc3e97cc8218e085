// Shared by the linear-modal-ROM and periodic-tracking tests: the shipped SSMTool cantilever at
// a few elements, a tip transverse force, the law reading tip displacement and tip velocity,
// the tip displacement observed, and the proportional spectrum of the model.
#pragma once

#include <ssmkit/control/feedback_law.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/mechanical_control.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>

#include <string>
#include <vector>

namespace ssmkit::control::testing {

struct BeamControlCase {
  fem::FemModel model;
  int tip = -1;                      // free-DOF index of the tip transverse displacement
  ssm::MechanicalSpectrum spectrum;  // proportional (Rayleigh), `modes` modes
  ssm::MechanicalControlPorts ports; // u at the tip; y = (w_tip, v_tip); observed w_tip
  Eigen::VectorXd b, h;              // the tip unit vector (load and output)

  static fem::ModelConfig config_of(int elements) {
    return fem::load_model_config(std::string(SSMKIT_SOURCE_DIR) + "/data/configs/ssmtool-vonkarman-beam.yaml",
                                  {"mesh.elements=" + std::to_string(elements)});
  }
  explicit BeamControlCase(int elements, int modes = 6) : model(fem::build_model(config_of(elements))) {
    const fem::ModelConfig& config = model.config;
    const Eigen::SparseMatrix<double>& H = model.system.outputs;
    for (int k = 0; k < H.outerSize() && tip < 0; ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it) tip = static_cast<int>(it.col());
    const Eigen::Index n = model.system.dof();
    ssm::MechanicalSpectrumOptions so;
    so.count = modes;
    so.rayleigh = ssm::RayleighDamping{config.damping.alpha, config.damping.beta};
    spectrum = ssm::mechanical_spectrum(model.system, so, model.system.strain.B);
    b = Eigen::VectorXd::Unit(n, tip);
    h = b;
    ports = ssm::MechanicalControlPorts::collocated(n, tip);
  }
};

/// The index of the law's term y^powers * trig(harmonic phi) (input 0).
inline int term_index(const PeriodicFeedbackLaw& law, std::vector<int> powers, int harmonic, Trig trig = Trig::cosine) {
  for (std::size_t q = 0; q < law.terms.size(); ++q)
    if (law.terms[q].output_powers == powers && law.terms[q].harmonic == harmonic && law.terms[q].trig == trig)
      return static_cast<int>(q);
  return -1;
}

/// u = sum over {1, y0, y1} x {1, cos, sin}: the Taylor-Fourier family Upsilon = 1, harmonics {0, 1}, two outputs.
inline PeriodicFeedbackLaw tip_law(double omega) {
  TaylorFourierFamily family;
  family.taylor_order = 1;
  family.harmonics = {0, 1};
  family.outputs = 2;
  return PeriodicFeedbackLaw::taylor_fourier(omega, family);
}

}  // namespace ssmkit::control::testing
