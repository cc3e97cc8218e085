// `ssmkit run`: the main job on its defaults — periodic tracking control of a 10^4-DOF von Karman
// cantilever through its SSM against a linear-ROM design, both checked on the full model
// (control_job.hpp; the embedded config is data/configs/vonkarman-beam-control.yaml). The
// paper's pendulum is `ssmkit pendulum`.
#include "command.hpp"
#include "control_job.hpp"

#include <iostream>

namespace {

void setup_run(CLI::App& app) {
  auto args = std::make_shared<ssmkit::cli::ControlJobArguments>();
  args->out = "out";
  auto* run = app.add_subcommand("run",
                                 "the main job on its defaults: SSM-based periodic control of a 10^4-DOF von Karman cantilever, "
                                 "checked on the full model against a linear-ROM design (ssmkit control with the embedded "
                                 "data/configs/vonkarman-beam-control.yaml)");
  run->add_option("--out", args->out, "output folder (results.json, sweep.csv, tracking.csv, PNG)")->capture_default_str();
  run->add_option("--set", args->overrides, "override a key of the embedded config, e.g. --set mesh.elements=60 (repeatable)");
  run->add_flag("!--no-plots", args->plots, "skip the PNG plots");
  run->callback([args] {
    std::cerr << "ssmkit run: the control job on its embedded default, output in " << args->out << "/\n";
    ssmkit::cli::run_control_job(*args, std::cerr, std::cout);
  });
}

const bool registered =
    ssmkit::cli::register_command({"run", "the main job on its defaults (periodic control of a 10^4-DOF beam)", &setup_run});

}  // namespace
