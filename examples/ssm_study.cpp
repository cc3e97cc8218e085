// The SSM study through the library: backbone and forced response of the shipped SSMTool beam
// (data/configs/ssmtool-vonkarman-beam.yaml, its ssm: section's settings), printed as the JSON
// that `ssmkit ssm` writes for the same stage (ReducedDynamicsStudy::to_json).
//   ssm_study data/configs/ssmtool-vonkarman-beam.yaml > reduced_dynamics.json
#include <ssmkit/core/allocator.hpp>
#include <ssmkit/fem/model.hpp>
#include <ssmkit/ssm/study.hpp>

#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
  using namespace ssmkit;
  if (argc != 2) return std::fprintf(stderr, "usage: ssm_study CONFIG\n"), 2;
  tune_allocator();  // large factorisations reuse the heap's blocks (core/allocator.hpp), as the CLI does
  const fem::FemModel model = fem::build_model(fem::parse_model_config(fem::read_config_text(argv[1]), argv[1]));
  const MechanicalSystem& sys = model.system;
  ssm::SpectrumForOrderOptions so;  // master: the first mode; modes up to 1.1 x 7 x w_1
  so.order = 7;
  const ssm::StudySpectrum spectrum = ssm::spectrum_for_order(sys, so);
  ssm::MechanicalSsmOptions mo;
  mo.order = 7;
  const ssm::SsmStudy study = ssm::study_ssm(sys, spectrum, mo);
  ssm::ReducedDynamicsOptions ro;
  ro.orders = {3, 5, 7};
  ro.forcing = ssm::StudyForcing{.shape = sys.actuators.col(0), .name = "body_force", .eps = 5e-4};
  const ssm::ReducedDynamicsStudy rd = ssm::study_reduced_dynamics(sys, spectrum, study, ro);
  for (const auto& b : rd.top_backbone()) std::fprintf(stderr, "backbone: amplitude %.6g m at %.6g rad/s\n", b.amplitude, b.frequency);
  std::cout << rd.to_json() << '\n';
}
