// The SSM study from Python (study_run.hpp): the stages of `ssmkit ssm` as library calls, and
// every result table as numpy columns named by the keys results.json uses for them (one row per
// point of every reported order, the order a column), the large matrices (the SSM's coefficients,
// the mode shapes) as read-only views of the study's memory.
#include "study_run.hpp"

#include "numpy_views.hpp"

#include <ssmkit/core/error.hpp>

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>

namespace ssmkit::python {
namespace {

using Reduced = ssm::ReducedDynamicsStudy;

ssm::StudyForcing forcing_of(const MechanicalSystem& sys, const py::dict& d) {
  ssm::StudyForcing f;
  for (const auto& item : d) {
    const std::string key = item.first.cast<std::string>();
    require(key == "load" || key == "eps" || key == "harmonic" || key == "omega_range" || key == "points" || key == "nodes" ||
                key == "nonautonomous_order",
            "ssm_study: forcing key", key, "one of load, eps, harmonic, omega_range, points, nodes, nonautonomous_order");
  }
  const int load = d.contains("load") ? d["load"].cast<int>() : 0;
  require(load >= 0 && load < sys.actuators.cols(), "ssm_study: forcing['load']", load,
          sys.actuators.cols() ? "a load column 0.." + std::to_string(sys.actuators.cols() - 1) : std::string("a load (the system has none)"));
  f.shape = sys.actuators.col(load);
  if (load < static_cast<int>(sys.actuator_names.size())) f.name = sys.actuator_names[static_cast<std::size_t>(load)];
  if (d.contains("eps")) f.eps = d["eps"].cast<double>();
  if (d.contains("harmonic")) f.harmonic = d["harmonic"].cast<int>();
  if (d.contains("omega_range")) {
    const auto r = d["omega_range"].cast<std::vector<double>>();
    require(r.size() == 2, "ssm_study: forcing['omega_range']", r.size(), "[low, high] (multiples of the first master frequency)");
    f.omega_low = r[0];
    f.omega_high = r[1];
  }
  if (d.contains("points")) f.points = d["points"].cast<int>();
  if (d.contains("nodes")) f.interpolation_nodes = d["nodes"].cast<int>();  // the study checks 2..64
  // None or absent: order - 1 at each reported order (the study checks the range).
  if (d.contains("nonautonomous_order") && !d["nonautonomous_order"].is_none()) f.nonautonomous_order = d["nonautonomous_order"].cast<int>();
  return f;
}

ssm::SteadyStateMethod steady_state_method(const std::string& name) {
  for (const ssm::SteadyStateMethod m : {ssm::SteadyStateMethod::automatic, ssm::SteadyStateMethod::shooting, ssm::SteadyStateMethod::periods})
    if (name == ssm::to_string(m)) return m;
  throw Error("ssm_study: validation['method']", name, "one of auto, shooting, periods");
}

const Reduced& reduced_of(const StudyRun& r, const char* what) {
  require(r.reduced.has_value(), std::string("Study.") + what, "not computed", "a system with outputs (the reduced dynamics are read there)");
  return *r.reduced;
}

py::dict backbone_table(const Reduced& rd) {
  py::dict t;
  if (rd.multimode) {
    const auto& b = rd.multi_backbone;
    const auto outputs = static_cast<Eigen::Index>(rd.output_names.size()), pairs = static_cast<Eigen::Index>(rd.pair_modes.size());
    t["order"] = column(b, [](const auto& p) { return p.order; });
    t["branch"] = column(b, [](const auto& p) { return p.branch; });
    t["frequency_rad_s"] = column(b, [](const auto& p) { return p.frequency; });
    t["amplitude"] = column(b, [&](const auto& p) { return p.outputs(rd.output_row); });
    t["amplitudes"] = matrix_column(b, [](const auto& p) -> const Eigen::VectorXd& { return p.outputs; }, outputs, "backbone amplitudes");
    t["master_amplitudes"] = matrix_column(b, [](const auto& p) -> const Eigen::VectorXd& { return p.masters; }, pairs, "backbone masters");
    t["family"] = string_column(b, [](const auto& p) { return p.family; });
    return t;
  }
  const auto& b = rd.backbone;
  t["order"] = column(b, [](const auto& p) { return p.order; });
  t["amplitude"] = column(b, [](const auto& p) { return p.amplitude; });
  t["frequency_rad_s"] = column(b, [](const auto& p) { return p.frequency; });
  t["damping"] = column(b, [](const auto& p) { return p.damping; });
  t["rho"] = column(b, [](const auto& p) { return p.rho; });
  return t;
}

py::dict frc_table(const Reduced& rd) {
  py::dict t;
  if (rd.multimode) {
    const auto& f = rd.multi_frc;
    const auto outputs = static_cast<Eigen::Index>(rd.output_names.size()), pairs = static_cast<Eigen::Index>(rd.pair_modes.size());
    t["order"] = column(f, [](const auto& p) { return p.order; });
    t["omega_rad_s"] = column(f, [](const auto& p) { return p.omega; });
    t["amplitude"] = column(f, [&](const auto& p) { return p.outputs(rd.output_row); });
    t["stable"] = column(f, [](const auto& p) { return p.stable; });
    t["branch"] = column(f, [](const auto& p) { return p.branch; });
    t["amplitudes"] = matrix_column(f, [](const auto& p) -> const Eigen::VectorXd& { return p.outputs; }, outputs, "frc amplitudes");
    t["master_amplitudes"] = matrix_column(f, [](const auto& p) -> const Eigen::VectorXd& { return p.masters; }, pairs, "frc masters");
    t["modal_amplitudes"] = matrix_column(f, [](const auto& p) -> const Eigen::VectorXd& { return p.modal; }, pairs, "frc modal");
    t["states"] = matrix_column(f, [](const auto& p) -> const Eigen::VectorXd& { return p.state; }, 2 * pairs, "frc states");
    t["decay"] = column(f, [](const auto& p) { return p.decay; });
    if (std::any_of(f.begin(), f.end(), [](const auto& p) { return p.harmonics.size() > 0; }))
      t["harmonics"] = complex_matrix_column(f, [](const auto& p) -> const Eigen::MatrixXcd& { return p.harmonics; });
    return t;
  }
  const auto& f = rd.frc;
  t["order"] = column(f, [](const auto& p) { return p.order; });
  t["omega_rad_s"] = column(f, [](const auto& p) { return p.omega; });
  t["amplitude"] = column(f, [](const auto& p) { return p.amplitude; });
  t["stable"] = column(f, [](const auto& p) { return p.stable; });
  t["branch"] = column(f, [](const auto& p) { return p.branch; });
  t["rho"] = column(f, [](const auto& p) { return p.rho; });
  t["trusted"] = column(f, [](const auto& p) { return p.trusted; });
  if (std::any_of(f.begin(), f.end(), [](const auto& p) { return p.harmonics.size() > 0; }))
    t["harmonics"] = complex_matrix_column(f, [](const auto& p) -> const Eigen::MatrixXcd& { return p.harmonics; });
  return t;
}

py::dict bifurcation_table(const Reduced& rd) {
  const auto& b = rd.bifurcations;
  py::dict t;
  t["type"] = string_column(b, [](const auto& p) { return ssm::to_string(p.type); });
  t["order"] = column(b, [](const auto& p) { return p.order; });
  t["branch"] = column(b, [](const auto& p) { return p.branch; });
  t["segment"] = column(b, [](const auto& p) { return p.segment; });
  t["omega_rad_s"] = column(b, [](const auto& p) { return p.omega; });
  t["amplitude"] = column(b, [](const auto& p) { return p.amplitude; });
  t["frequency_rad_s"] = column(b, [](const auto& p) { return p.frequency; });
  return t;
}

py::dict residual_table(const Reduced& rd) {
  const auto& r = rd.residuals;
  py::dict t;
  t["order"] = column(r, [](const auto& p) { return p.order; });
  t["rho"] = column(r, [](const auto& p) { return p.rho; });
  t["amplitude"] = column(r, [](const auto& p) { return p.amplitude; });
  t["relative_residual"] = column(r, [](const auto& p) { return p.relative_residual; });
  return t;
}

py::dict reduced_dynamics_table(const Reduced& rd, int dimension) {
  const auto& m = rd.reduced_dynamics;
  py::dict t;
  t["row"] = column(m, [](const auto& p) { return p.row; });
  py::array_t<int> exponents({static_cast<py::ssize_t>(m.size()), static_cast<py::ssize_t>(dimension)});
  auto e = exponents.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m.size(); ++i) {
    require(static_cast<int>(m[i].exponents.size()) == dimension, "reduced_dynamics exponents", m[i].exponents.size(),
            "the SSM's dimension " + std::to_string(dimension));
    for (int k = 0; k < dimension; ++k) e(static_cast<py::ssize_t>(i), k) = m[i].exponents[static_cast<std::size_t>(k)];
  }
  t["exponents"] = exponents;
  t["coefficient"] = column(m, [](const auto& p) { return p.coefficient; });
  return t;
}

py::dict validation_table(const ssm::FullModelCheck& c, py::handle owner) {
  py::dict v;
  py::dict forced;
  if (!c.multi_forced.empty()) {
    const auto& f = c.multi_forced;
    const auto outputs = static_cast<Eigen::Index>(c.output_names.size());
    forced["omega_rad_s"] = column(f, [](const auto& p) { return p.omega; });
    forced["branch"] = column(f, [](const auto& p) { return p.branch; });
    forced["amplitudes_full"] = matrix_column(f, [](const auto& p) -> const Eigen::VectorXd& { return p.amplitude_full; }, outputs,
                                              "validation amplitudes_full");
    // points x outputs x orders
    const auto orders = static_cast<py::ssize_t>(f.front().orders.size());
    py::array_t<double> rom({static_cast<py::ssize_t>(f.size()), static_cast<py::ssize_t>(outputs), orders});
    py::array_t<double> err({static_cast<py::ssize_t>(f.size()), static_cast<py::ssize_t>(outputs), orders});
    auto r = rom.mutable_unchecked<3>();
    auto e = err.mutable_unchecked<3>();
    for (std::size_t i = 0; i < f.size(); ++i)
      for (Eigen::Index o = 0; o < outputs; ++o)
        for (py::ssize_t k = 0; k < orders; ++k) {
          r(static_cast<py::ssize_t>(i), o, k) = f[i].amplitude_rom(o, k);
          e(static_cast<py::ssize_t>(i), o, k) = f[i].relative_error(o, k);
        }
    forced["orders"] = f.front().orders;
    forced["amplitudes_rom"] = rom;
    forced["relative_errors"] = err;
    forced["periods"] = column(f, [](const auto& p) { return p.periods; });
    forced["periodicity_defect"] = column(f, [](const auto& p) { return p.periodicity_defect; });
    forced["decay_rate"] = column(f, [](const auto& p) { return p.decay; });
    forced["integrator_success"] = column(f, [](const auto& p) { return p.integrator_success; });
    v["outputs"] = c.output_names;
  } else {
    const auto& f = c.forced;
    forced["omega_rad_s"] = column(f, [](const auto& p) { return p.omega; });
    forced["amplitude_rom"] = column(f, [](const auto& p) { return p.amplitude_rom; });
    forced["amplitude_full"] = column(f, [](const auto& p) { return p.amplitude_full; });
    forced["relative_error"] = column(f, [](const auto& p) { return p.relative_error; });
    forced["rho"] = column(f, [](const auto& p) { return p.rho; });
    forced["inside_trusted_domain"] = column(f, [](const auto& p) { return p.inside_trusted_domain; });
    forced["periods"] = column(f, [](const auto& p) { return p.periods; });
    forced["integrator_success"] = column(f, [](const auto& p) { return p.integrator_success; });
    forced["shooting"] = column(f, [](const auto& p) { return p.shooting; });
    forced["periodicity_defect"] = column(f, [](const auto& p) { return p.periodicity_defect; });
    forced["newton_steps"] = column(f, [](const auto& p) { return p.newton_steps; });
  }
  v["forced_steady_states"] = forced;
  if (c.free_decay) {
    const auto& d = *c.free_decay;
    py::dict decay;
    decay["rho0"] = d.rho0;
    decay["periods"] = d.periods;
    decay["relative_rms_error"] = d.relative_rms_error;
    decay["integrator_success"] = d.integrator_success;
    decay["times"] = view_of(d.times, owner);
    decay["full"] = view_of(d.full, owner);
    decay["rom"] = view_of(d.rom, owner);
    v["free_decay"] = decay;
  }
  return v;
}

}  // namespace

void stage_checkpoint(const std::string&) {
  const py::gil_scoped_acquire acquire;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

std::shared_ptr<StudyRun> run_study(std::shared_ptr<const MechanicalSystem> system, const StudyArguments& a) {
  auto run = std::make_shared<StudyRun>();
  run->system = std::move(system);
  const MechanicalSystem& sys = *run->system;
  require(!a.orders.empty(), "ssm_study: orders", "[]", "at least one order");
  const int top = *std::max_element(a.orders.begin(), a.orders.end());
  std::optional<ssm::StudyForcing> forcing;
  if (a.forcing) forcing = forcing_of(sys, *a.forcing);
  // What the later stages would reject, before the spectrum and the SSM are computed.
  if (forcing)
    require(forcing->nonautonomous_order >= -1 && forcing->nonautonomous_order <= top - 1, "ssm_study: forcing.nonautonomous_order",
            forcing->nonautonomous_order, "0.." + std::to_string(top - 1) + " (below the highest order), or None for order - 1 at each order");
  const ssm::SteadyStateMethod method = steady_state_method(a.check_method);
  const py::gil_scoped_release release;
  stage_checkpoint("the spectrum");
  ssm::SpectrumForOrderOptions so;
  so.order = top;
  so.count = a.modes;
  so.master_modes.clear();
  for (int m : a.master_modes) so.master_modes.push_back(m - 1);
  so.master_frequency_range = a.master_frequency_range;
  so.where = "ssm_study";
  run->spectrum = ssm::spectrum_for_order(sys, so);
  run->json.push_back(run->spectrum.to_json());
  stage_checkpoint("the SSM");
  ssm::MechanicalSsmOptions mo;
  mo.order = top;
  if (a.style == "graph") mo.style = ssm::ParametrizationStyle::graph;
  else require(a.style == "normal_form", "ssm_study: style", a.style, "normal_form or graph");
  run->ssm = ssm::study_ssm(sys, run->spectrum, mo);
  run->json.push_back(run->ssm.to_json(run->spectrum));
  if (sys.outputs.rows() > 0) {
    stage_checkpoint("the reduced dynamics");
    ssm::ReducedDynamicsOptions ro;
    ro.orders = a.orders;
    ro.output_row = a.output;
    ro.backbone_points = a.backbone_points;
    ro.backbone_max_amplitude = a.backbone_max_amplitude;
    ro.forcing = forcing;
    ro.where = "ssm_study";
    run->reduced = ssm::study_reduced_dynamics(sys, run->spectrum, run->ssm, ro);
    run->json.push_back(run->reduced->to_json());
    ssm::FullModelCheckOptions vo;
    vo.frequencies = a.check_frequencies;
    vo.periods = a.check_periods;
    vo.method = method;
    vo.free_decay = a.free_decay;
    vo.modulation_cycles = a.modulation_cycles;
    vo.checkpoint = stage_checkpoint;
    run->check = ssm::check_on_full_model(sys, run->ssm, *run->reduced, vo);
    run->json.push_back(run->check->to_json());
  }
  return run;
}

void bind_study(py::module_& m) {
  // Each table property builds its columns on access; the views (W, V, R, master vectors, mode
  // shapes, the free decay's time series) are read-only and keep the StudyRun alive.
  py::class_<StudyRun, std::shared_ptr<StudyRun>>(m, "StudyRun")
      .def_readonly("json", &StudyRun::json)
      .def_property_readonly("order", [](const StudyRun& r) { return r.ssm.ssm.order(); })
      .def_property_readonly("dimension", [](const StudyRun& r) { return r.ssm.ssm.dimension(); })
      .def_property_readonly("dof", [](const StudyRun& r) { return r.ssm.ssm.dof(); })
      .def("displacement_at", [](const StudyRun& r, const Eigen::VectorXcd& p, int order) {
        require(p.size() == r.ssm.ssm.dimension(), "displacement_at: p", p.size(), "the SSM's dimension " + std::to_string(r.ssm.ssm.dimension()));
        return Eigen::VectorXcd(r.ssm.ssm.displacement_at(p, order));
      }, py::arg("p"), py::arg("order") = 0)
      .def("velocity_at", [](const StudyRun& r, const Eigen::VectorXcd& p, int order) {
        require(p.size() == r.ssm.ssm.dimension(), "velocity_at: p", p.size(), "the SSM's dimension " + std::to_string(r.ssm.ssm.dimension()));
        return Eigen::VectorXcd(r.ssm.ssm.velocity_at(p, order));
      }, py::arg("p"), py::arg("order") = 0)
      .def("reduced_at", [](const StudyRun& r, const Eigen::VectorXcd& p, int order) {
        require(p.size() == r.ssm.ssm.dimension(), "reduced_at: p", p.size(), "the SSM's dimension " + std::to_string(r.ssm.ssm.dimension()));
        return Eigen::VectorXcd(r.ssm.ssm.reduced_at(p, order));
      }, py::arg("p"), py::arg("order") = 0)
      .def_property_readonly("master_eigenvalues", [](const StudyRun& r) { return Eigen::VectorXcd(r.ssm.ssm.master_eigenvalues()); })
      .def_property_readonly("W", [](py::object self) { return view_of(self.cast<const StudyRun&>().ssm.ssm.displacement(), self); })
      .def_property_readonly("V", [](py::object self) { return view_of(self.cast<const StudyRun&>().ssm.ssm.velocity(), self); })
      .def_property_readonly("R", [](py::object self) { return view_of(self.cast<const StudyRun&>().ssm.ssm.reduced(), self); })
      .def_property_readonly("master_vectors", [](py::object self) { return view_of(self.cast<const StudyRun&>().ssm.ssm.master_vectors(), self); })
      .def_property_readonly("exponents", [](const StudyRun& r) {
        const MultiIndexSet& set = r.ssm.ssm.index_set();
        py::array_t<int> e({static_cast<py::ssize_t>(set.size()), static_cast<py::ssize_t>(set.variables())});
        auto out = e.mutable_unchecked<2>();
        for (Eigen::Index i = 0; i < set.size(); ++i) {
          const auto m = set.exponents(i);
          for (int k = 0; k < set.variables(); ++k) out(i, k) = m[static_cast<std::size_t>(k)];
        }
        return e;
      })
      .def_property_readonly("spectrum", [](py::object self) {
        const StudyRun& r = self.cast<const StudyRun&>();
        const ssm::MechanicalSpectrum& s = r.spectrum.spectrum;
        py::dict d;
        d["eigenvalues"] = view_of(s.eigenvalues, self);
        d["natural_frequencies_rad_s"] = view_of(s.frequencies, self);
        d["damping_ratios"] = view_of(s.damping_ratios, self);
        d["shapes"] = view_of(s.modes, self);
        d["vectors"] = view_of(s.vectors, self);
        std::vector<int> masters;
        for (int k : r.spectrum.master_modes) masters.push_back(k + 1);
        d["master_modes"] = masters;
        return d;
      })
      .def_property_readonly("multimode", [](const StudyRun& r) { return r.reduced && r.reduced->multimode; })
      .def_property_readonly("output_names", [](const StudyRun& r) {
        return r.reduced && r.reduced->multimode ? r.reduced->output_names : r.system->output_names;
      })
      .def_property_readonly("backbone", [](const StudyRun& r) { return backbone_table(reduced_of(r, "backbone")); })
      .def_property_readonly("frc", [](const StudyRun& r) { return frc_table(reduced_of(r, "frc")); })
      .def_property_readonly("bifurcations", [](const StudyRun& r) { return bifurcation_table(reduced_of(r, "bifurcations")); })
      .def_property_readonly("invariance_residual", [](const StudyRun& r) { return residual_table(reduced_of(r, "invariance_residual")); })
      .def_property_readonly("reduced_dynamics", [](const StudyRun& r) {
        return reduced_dynamics_table(reduced_of(r, "reduced_dynamics"), r.ssm.ssm.dimension());
      })
      .def_property_readonly("gamma", [](const StudyRun& r) {
        const std::vector<std::complex<double>>& g = reduced_of(r, "gamma").gamma;
        return Eigen::VectorXcd(Eigen::Map<const Eigen::VectorXcd>(g.data(), static_cast<Eigen::Index>(g.size())));
      })
      .def_property_readonly("output_coefficients", [](const StudyRun& r) {
        return Eigen::VectorXcd(reduced_of(r, "output_coefficients").output_coefficients.transpose());
      })
      .def_property_readonly("validation", [](py::object self) -> py::object {
        const StudyRun& r = self.cast<const StudyRun&>();
        if (!r.check) return py::none();
        return validation_table(*r.check, self);
      });
}

}  // namespace ssmkit::python
