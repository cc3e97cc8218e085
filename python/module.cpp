// The extension module ssmkit._ssmkit (pybind11): the commands' jobs as functions returning the
// results.json they write (the same code as the command-line tool: apps/ssmkit, linked as one
// object library); a model loaded from a config with its matrices, loads, outputs, force and slow
// modes, or a system from arrays with a Python force (and tangent) as a BlackBoxForce; the SSM
// and control studies as library calls (study_run.hpp, control_run.hpp) and full-model time
// integration. python/ssmkit/__init__.py wraps it (dicts, scipy.sparse matrices).
//
// Long calls release the GIL. While a job runs, SIGINT and SIGTERM go to the tool's own handler
// (a flag the job reads at each stage boundary, where it stops with the finished files kept);
// the job's Interrupted then becomes KeyboardInterrupt, and Python's handlers come back after the
// call. A library call keeps Python's handler and checks it at its stage boundaries and in every
// Python callable. ssmkit::Error becomes ssmkit.Error with the same message.
#include "control_config.hpp"
#include "control_job.hpp"
#include "control_run.hpp"
#include "model_source.hpp"
#include "numpy_views.hpp"
#include "output_files.hpp"
#include "ssm_config.hpp"
#include "ssm_job.hpp"
#include "study_run.hpp"

#include <ssmkit/core/black_box_force.hpp>
#include <ssmkit/core/error.hpp>
#include <ssmkit/core/ode.hpp>
#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/core/version.hpp>
#include <ssmkit/fem/config_reader.hpp>
#include <ssmkit/ssm/mechanical_spectrum.hpp>
#include <ssmkit/ssm/study.hpp>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using namespace ssmkit;
using python::view_of;

/// The tool's SIGINT/SIGTERM handlers for the lifetime of the object, Python's before and after.
class ToolSignals {
 public:
  ToolSignals() {
    sigaction(SIGINT, nullptr, &previous_int_);
    sigaction(SIGTERM, nullptr, &previous_term_);
    cli::install_interrupt_handlers();
  }
  ~ToolSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  ToolSignals(const ToolSignals&) = delete;
  ToolSignals& operator=(const ToolSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

/// Runs a job with the GIL released and the tool's signal handling; returns its JSON as text.
template <class Job>
std::string run_job(Job&& job) {
  std::string text;
  {
    const ToolSignals signals;
    const py::gil_scoped_release release;
    try {
      text = job().dump();
    } catch (const cli::Interrupted& e) {
      const py::gil_scoped_acquire acquire;
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
      throw py::error_already_set();
    }
  }
  return text;
}

/// A model built from a config (or a user's model's files), kept alive by Python.
class Model {
 public:
  Model(const std::string& config, const std::vector<std::string>& overrides)
      : config_(config), tree_(fem::load_config(config, overrides)) {
    fem::BuildOptions build;
    build.check_positive_definite = false;
    source_ = std::make_unique<cli::ModelSource>(tree_, build);
  }
  const fem::ConfigTree& tree() const { return tree_; }
  const MechanicalSystem& system() const { return source_->system(); }
  std::string description() const { return source_->description(); }
  std::string element() const { return source_->element(); }
  double setup_seconds() const { return source_->setup_seconds(); }
  const std::string& config() const { return config_; }

 private:
  std::string config_;
  fem::ConfigTree tree_;
  std::unique_ptr<cli::ModelSource> source_;
};

/// The config's `ssm:` section (apps/ssmkit/ssm_config.hpp, its defaults where a key is missing)
/// as ssm_study's keyword arguments: ssm_study(model, **arguments) runs what `ssmkit ssm` runs.
py::dict ssm_arguments(const fem::ConfigTree& tree) {
  const cli::SsmJobConfig c = cli::parse_ssm_config(tree);
  py::dict d;
  if (c.master_frequency_range.empty()) d["master_modes"] = c.master_modes;
  else d["master_frequency_range"] = c.master_frequency_range;
  d["orders"] = c.orders;
  d["modes"] = c.modes;
  d["style"] = ssm::to_string(c.style);
  if (!c.output.empty()) d["output"] = c.output;
  if (c.forcing.enabled) {
    py::dict f;
    f["load"] = c.forcing.load;
    f["eps"] = c.forcing.eps;
    f["harmonic"] = c.forcing.harmonic;
    f["omega_range"] = py::make_tuple(c.forcing.omega_low, c.forcing.omega_high);
    f["points"] = c.forcing.points;
    f["nodes"] = c.forcing.nodes;
    f["nonautonomous_order"] = c.forcing.nonautonomous_order >= 0 ? py::object(py::int_(c.forcing.nonautonomous_order)) : py::none();
    d["forcing"] = f;
  } else {
    d["forcing"] = py::none();
  }
  py::dict b;
  b["points"] = c.backbone.points;
  b["max_amplitude"] = c.backbone.max_amplitude;
  d["backbone"] = b;
  py::dict v;
  v["frequencies"] = c.validation.frequencies;
  v["periods"] = c.validation.periods;
  v["free_decay"] = c.validation.free_decay;
  v["method"] = ssm::to_string(c.validation.method);
  v["modulation_cycles"] = c.validation.modulation_cycles;
  d["validation"] = v;
  return d;
}

/// The config's `control:` section (apps/ssmkit/control_config.hpp) as control_study's keyword
/// arguments (outputs and the actuator by name): control_study(model, **arguments) runs what
/// `ssmkit control` runs.
py::dict control_arguments(const fem::ConfigTree& tree) {
  const cli::ControlJobConfig c = cli::parse_control_config(tree);
  py::dict d;
  d["actuator"] = c.actuator;
  d["feedback_displacements"] = c.feedback_displacements;
  d["feedback_velocities"] = c.feedback_velocities;
  d["tracked"] = c.tracked;
  d["master_modes"] = c.master_modes;
  d["ssm_order"] = c.ssm_order;
  d["parametric_order"] = c.parametric_order;
  d["modes"] = c.modes;
  d["threads"] = c.threads;
  d["damping_ratio"] = c.damping_ratio;
  py::dict law;
  law["frequency"] = c.law.frequency;
  law["taylor_order"] = c.law.taylor_order;
  law["harmonics"] = c.law.harmonics;
  law["fit_gains"] = c.law.fit_gains;
  law["gain_regularization"] = c.law.gain_regularization;
  d["law"] = law;
  py::dict reference;
  reference["frequency"] = c.reference.frequency;
  reference["amplitudes"] = c.reference.amplitudes;
  d["reference"] = reference;
  py::dict fit;
  fit["steps_per_period"] = c.fit.steps_per_period;
  fit["periodicity_weight"] = c.fit.periodicity_weight;
  fit["effort_bound"] = c.fit.effort_bound;
  fit["effort_weight"] = c.fit.effort_weight;
  fit["max_iterations"] = c.fit.max_iterations;
  d["fit"] = fit;
  py::dict check;
  check["periods"] = c.check.periods;
  check["measure_periods"] = c.check.measure_periods;
  check["samples_per_period"] = c.check.samples_per_period;
  check["relative_tolerance"] = c.check.relative_tolerance;
  check["divergence_bound"] = c.check.divergence_bound;
  d["check"] = check;
  return d;
}

/// The slowest `count` modes of a system (the spectrum `ssmkit ssm` uses: shift-invert Lanczos,
/// the strain form when the system has one, its Rayleigh damping): frequencies, damping ratios,
/// eigenvalues, and the shapes and complex eigenvectors as views of the spectrum, which they keep alive.
py::dict modes_of(const MechanicalSystem& system, int count, const std::string& where) {
  require(count >= 1 && count < system.dof(), where + ": count", count,
          "1 .. " + std::to_string(system.dof() - 1) + " (fewer than the free DOF)");
  auto spectrum = std::make_shared<ssm::MechanicalSpectrum>();
  {
    const py::gil_scoped_release release;
    ssm::MechanicalSpectrumOptions o;
    o.count = count;
    o.rayleigh = system.rayleigh;
    *spectrum = ssm::mechanical_spectrum(system, o, system.strain.B);
  }
  const py::object owner = py::cast(spectrum);
  py::dict d;
  d["frequencies_rad_s"] = view_of(spectrum->frequencies, owner);
  d["damping_ratios"] = view_of(spectrum->damping_ratios, owner);
  d["eigenvalues"] = view_of(spectrum->eigenvalues, owner);
  d["shapes"] = view_of(spectrum->modes, owner);
  d["vectors"] = view_of(spectrum->vectors, owner);
  return d;
}

/// A Python callable kept by C++ callbacks that may outlive any GIL-holding scope: its last
/// owner releases it with the GIL held.
std::shared_ptr<py::function> held_callable(const py::object& callable) {
  return {new py::function(callable.cast<py::function>()), [](py::function* f) {
            const py::gil_scoped_acquire acquire;
            delete f;
          }};
}

/// Ctrl-C inside a Python callable the library calls: thrown as a type the library's wrappers do
/// not turn into an ssmkit::Error (they catch std::exception; exception_ptr carries it across the
/// SSM's threads and CVODE), raised as KeyboardInterrupt when it reaches the module.
struct PythonInterrupt {};

/// A held callable called under the GIL: a Python exception comes back as py::error_already_set
/// (the callers name the call), KeyboardInterrupt as PythonInterrupt.
template <class... Args>
py::object call_python(const py::function& f, Args&&... args) {
  try {
    return f(std::forward<Args>(args)...);
  } catch (py::error_already_set& e) {
    if (e.matches(PyExc_KeyboardInterrupt)) throw PythonInterrupt{};
    throw;
  }
}

/// x as a fresh numpy array (the callable may keep or change it: C++'s x is not exposed).
py::array_t<double> numpy_copy(const Eigen::Ref<const Eigen::VectorXd>& x) {
  py::array_t<double> a(x.size());
  std::copy(x.data(), x.data() + x.size(), a.mutable_data());
  return a;
}

/// A Python callable's result as a C-contiguous array of n floats (numpy converts what it can);
/// anything else is an ssmkit::Error at `where`.
py::array_t<double, py::array::c_style | py::array::forcecast> vector_result(const py::object& r, Eigen::Index n,
                                                                              const std::string& where) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
  if (!a || a.ndim() != 1 || a.shape(0) != n) {
    PyErr_Clear();  // ensure() leaves the failed conversion's error set
    throw Error(where, a ? "an array of shape " + py::str(a.attr("shape")).cast<std::string>() : "a value that is not an array",
                "an array of N = " + std::to_string(n) + " floats");
  }
  return a;
}

/// The Python force f(x) as a ForceFunction: called under the GIL, its value checked for shape
/// (BlackBoxForce checks the values: finite, the call numbered, the DOF named).
ForceFunction python_force(const py::object& force, Eigen::Index n) {
  const std::shared_ptr<py::function> fn = held_callable(force);
  return [fn, n](const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) {
    const py::gil_scoped_acquire acquire;
    const auto a = vector_result(call_python(*fn, numpy_copy(x)), n, "System.force(x)");
    std::copy(a.data(), a.data() + n, out.data());
  };
}

/// The Python tangent df/dx(x) as a TangentFunction: a scipy.sparse.csc_matrix, N x N, finite.
TangentFunction python_tangent(const py::object& tangent, Eigen::Index n) {
  const std::shared_ptr<py::function> fn = held_callable(tangent);
  return [fn, n](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const py::gil_scoped_acquire acquire;
    py::object r;
    try {
      r = call_python(*fn, numpy_copy(x));
    } catch (const py::error_already_set& e) {
      throw Error(std::string("System.tangent(x) failed: ") + e.what());
    }
    Eigen::SparseMatrix<double> t;
    try {
      t = r.cast<Eigen::SparseMatrix<double>>();
    } catch (const py::cast_error&) {
      throw Error("System.tangent(x)", "a " + py::str(py::type::handle_of(r).attr("__name__")).cast<std::string>(),
                  "a scipy.sparse matrix N x N with N = " + std::to_string(n));
    }
    require(t.rows() == n && t.cols() == n, "System.tangent(x): shape", std::to_string(t.rows()) + " x " + std::to_string(t.cols()),
            "N x N with N = " + std::to_string(n));
    require_finite(t, "System.tangent(x): df/dx");
    return t;
  };
}

/// The user's tangent against the force's central difference along a probe direction v at a
/// probe point x = s u (s the force's step: where its quadratic and cubic parts balance):
/// (f(x + h v) - f(x - h v)) / 2h = df/dx(x) v + h^2 D3f(x)[v, v, v] / 6 + O(eps |f| / h), h = 1e-3 s,
/// so a right tangent agrees to ~1e-6 of |df/dx v|; more than 1e-4 is a wrong tangent (the DOF named).
void check_tangent(const BlackBoxForce& force) {
  const Eigen::Index n = force.dof();
  Eigen::VectorXd u(n), v(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    u(k) = std::sin(0.3 + 1.7 * static_cast<double>(k));
    v(k) = std::cos(1.1 + 0.9 * static_cast<double>(k)) + 0.3;
  }
  const double s = force.step();
  const Eigen::VectorXd x = s * u / u.norm();
  v /= v.norm();
  const double h = 1e-3 * s;
  Eigen::VectorXd plus(n), minus(n);
  force.evaluate(x + h * v, plus);
  force.evaluate(x - h * v, minus);
  const Eigen::VectorXd difference = (plus - minus) / (2 * h);
  const Eigen::VectorXd given = force.tangent(x) * v;
  const double scale = std::max(difference.cwiseAbs().maxCoeff(), given.cwiseAbs().maxCoeff());
  Eigen::Index dof = 0;
  const double error = (given - difference).cwiseAbs().maxCoeff(&dof);
  if (scale > 0 && error > 1e-4 * scale)
    throw Error("System.tangent", "df/dx(x) v = " + to_display(given(dof)) + " at DOF " + std::to_string(dof) +
                                      " where the force's central difference gives " + to_display(difference(dof)) +
                                      " (|x| = " + to_display(s) + ", a probe direction v)",
                "the derivative of the nonlinear force only (K not included), to 1e-4 of max |df/dx v| = " + to_display(scale));
}

/// A system given by arrays: M, K (and C or Rayleigh alpha, beta) from scipy.sparse, the nonlinear
/// force as a Python callable f(x) -> array (a BlackBoxForce: only its evaluations are used) and
/// optionally its tangent df/dx(x) -> scipy.sparse (else differences over K's pattern), loads and outputs.
/// Quadratic and cubic coefficient tensors in COO (tensor_force.hpp: 0-based indices, one entry per
/// canonical tuple j <= k (<= l) holding the symmetric tensor's value) as a TensorForce.
std::shared_ptr<TensorForce> tensor_force(Eigen::Index n, const Eigen::MatrixXi& quadratic_indices, const Eigen::VectorXd& quadratic_values,
                                          const Eigen::MatrixXi& cubic_indices, const Eigen::VectorXd& cubic_values) {
  require(quadratic_indices.rows() == quadratic_values.size() && (quadratic_indices.cols() == 3 || quadratic_values.size() == 0),
          "System: quadratic", std::to_string(quadratic_indices.rows()) + " x " + std::to_string(quadratic_indices.cols()) + " indices, " +
                                   std::to_string(quadratic_values.size()) + " values",
          "(i, j, k, value) arrays of one length");
  require(cubic_indices.rows() == cubic_values.size() && (cubic_indices.cols() == 4 || cubic_values.size() == 0), "System: cubic",
          std::to_string(cubic_indices.rows()) + " x " + std::to_string(cubic_indices.cols()) + " indices, " +
              std::to_string(cubic_values.size()) + " values",
          "(i, j, k, l, value) arrays of one length");
  std::vector<QuadraticEntry> q;
  std::vector<CubicEntry> c;
  q.reserve(static_cast<std::size_t>(quadratic_values.size()));
  c.reserve(static_cast<std::size_t>(cubic_values.size()));
  for (Eigen::Index e = 0; e < quadratic_values.size(); ++e)
    q.push_back({quadratic_indices(e, 0), quadratic_indices(e, 1), quadratic_indices(e, 2), quadratic_values(e)});
  for (Eigen::Index e = 0; e < cubic_values.size(); ++e)
    c.push_back({cubic_indices(e, 0), cubic_indices(e, 1), cubic_indices(e, 2), cubic_indices(e, 3), cubic_values(e)});
  return std::make_shared<TensorForce>(n, std::move(q), std::move(c));
}

std::shared_ptr<MechanicalSystem> make_system(const Eigen::SparseMatrix<double>& M, const Eigen::SparseMatrix<double>& K,
                                              const std::optional<Eigen::SparseMatrix<double>>& C,
                                              const std::optional<std::pair<double, double>>& rayleigh, const py::object& force,
                                              const py::object& tangent, const Eigen::MatrixXd& loads, const std::vector<std::string>& load_names,
                                              const std::optional<Eigen::SparseMatrix<double>>& outputs,
                                              const std::vector<std::string>& output_names, double amplitude_scale, double force_step,
                                              const Eigen::MatrixXi& quadratic_indices, const Eigen::VectorXd& quadratic_values,
                                              const Eigen::MatrixXi& cubic_indices, const Eigen::VectorXd& cubic_values) {
  auto s = std::make_shared<MechanicalSystem>();
  s->M = M;
  s->K = K;
  const Eigen::Index n = M.rows();
  const bool tensors = quadratic_values.size() > 0 || cubic_values.size() > 0;
  require(!(C && rayleigh), "System", "both C and rayleigh", "one of them (or neither: C = 0)");
  require(!force.is_none() || tangent.is_none(), "System: tangent", "given without a force", "the tangent of a force given with it");
  require(!(tensors && !force.is_none()), "System", "both a force and tensors", "one of them: a callable f(x) or quadratic/cubic tensors");
  if (C) {
    s->C = *C;
  } else if (rayleigh) {
    s->C = rayleigh->first * M + rayleigh->second * K;
    s->rayleigh = RayleighDamping{rayleigh->first, rayleigh->second};
  } else {
    s->C = Eigen::SparseMatrix<double>(n, n);
  }
  s->actuators = loads.size() ? loads : Eigen::MatrixXd::Zero(n, 0);
  s->actuator_names = load_names;
  if (outputs) s->outputs = *outputs;
  else s->outputs = Eigen::SparseMatrix<double>(0, n);
  s->output_names = output_names;
  s->amplitude_scale = amplitude_scale;
  if (tensors) s->force = tensor_force(n, quadratic_indices, quadratic_values, cubic_indices, cubic_values);
  if (!force.is_none()) {
    require(K.rows() == n && K.cols() == n, "System: K", std::to_string(K.rows()) + " x " + std::to_string(K.cols()),
            "N x N with N = " + std::to_string(n) + " (the size of M)");
    BlackBoxForceOptions o;
    o.name = "System.force (a Python callable)";
    o.step = force_step;
    TangentFunction t;
    if (tangent.is_none()) o.tangent_pattern = K;
    else t = python_tangent(tangent, n);
    auto box = std::make_shared<BlackBoxForce>(n, python_force(force, n), o, std::move(t));
    box->check_linear_part(K);
    if (!tangent.is_none()) check_tangent(*box);
    s->force = std::move(box);
  }
  s->validate();
  return s;
}

/// The full model M x'' + C x' + K x + f(x) = g(t) from (x0, v0), CVODE (the tool's full-model
/// runs: MechanicalOde::of, its strain form when the system has one), g a Python callable of t.
py::dict integrate_full_model(const MechanicalSystem& system, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                              const Eigen::VectorXd& times, const py::object& forcing, double rtol, double atol) {
  const Eigen::Index n = system.dof();
  require(x0.size() == n && v0.size() == n, "integrate: x0, v0", std::to_string(x0.size()) + ", " + std::to_string(v0.size()),
          "N = " + std::to_string(n) + " each");
  require(times.size() >= 1, "integrate: times", "[]", "the output times, ascending");
  MechanicalOde ode = MechanicalOde::of(system);
  std::shared_ptr<py::function> g;
  if (!forcing.is_none()) {
    g = held_callable(forcing);
    auto calls = std::make_shared<long>(0);
    ode.external = [g, n, calls](double t, const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                                 Eigen::Ref<Eigen::VectorXd> out) {
      const std::string where = "integrate: forcing(t) at t = " + to_display(t) + ", call " + std::to_string(++*calls);
      const py::gil_scoped_acquire acquire;
      py::object r;
      try {
        r = call_python(*g, t);
      } catch (const py::error_already_set& e) {
        throw Error(where + " failed: " + e.what());
      }
      const auto a = vector_result(r, n, where);
      for (Eigen::Index k = 0; k < n; ++k)
        if (!std::isfinite(a.data()[k])) throw Error(where, "g at DOF " + std::to_string(k) + " = " + to_display(a.data()[k]), "finite values");
      std::copy(a.data(), a.data() + n, out.data());
    };
  }
  OdeOptions o;
  o.relative_tolerance = rtol;
  o.absolute_tolerance = atol;
  Trajectory tr;
  {
    const py::gil_scoped_release release;
    tr = integrate(ode, x0, v0, times, o);
  }
  // The trajectory moved into a capsule that x, v and times share: x and v are the states' top and
  // bottom rows in place (column stride: the state's size), no copy.
  auto* held = new Trajectory(std::move(tr));
  const py::capsule owner(held, [](void* p) { delete static_cast<Trajectory*>(p); });
  const auto size = static_cast<py::ssize_t>(sizeof(double));
  const auto rows = static_cast<py::ssize_t>(held->states.rows()), columns = static_cast<py::ssize_t>(held->states.cols());
  py::dict d;
  d["times"] = py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(held->times.size())}, {size}, held->times.data(), owner);
  d["x"] = py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(n), columns}, {size, size * rows}, held->states.data(), owner);
  d["v"] = py::array(py::dtype::of<double>(), {rows - static_cast<py::ssize_t>(n), columns}, {size, size * rows},
                     held->states.data() + n, owner);
  d["success"] = held->summary.success;
  d["message"] = held->summary.message;
  d["steps"] = held->summary.steps;
  d["reached_time"] = held->summary.reached_time;
  return d;
}

/// The nonlinear force of `system` for a call at x, else an ssmkit::Error naming the call `where`
/// ("Model.force"): for a linear `kind` ("model") and for an x of the wrong size.
const NonlinearForce& force_at(const MechanicalSystem& system, const Eigen::VectorXd& x, const std::string& where,
                               const std::string& kind) {
  require(system.force != nullptr, where, "a linear " + kind, "a " + kind + " with a nonlinear force");
  require(x.size() == system.dof(), where + ": x", x.size(), "N = " + std::to_string(system.dof()));
  return *system.force;
}

/// A sparse matrix as (data, indices, indptr, shape): scipy.sparse.csc_matrix's constructor.
py::tuple csc(const Eigen::SparseMatrix<double>& a) {
  Eigen::SparseMatrix<double> c = a;
  c.makeCompressed();
  const auto nnz = static_cast<std::size_t>(c.nonZeros());
  std::vector<double> data(c.valuePtr(), c.valuePtr() + nnz);
  std::vector<int> indices(c.innerIndexPtr(), c.innerIndexPtr() + nnz);
  std::vector<int> indptr(c.outerIndexPtr(), c.outerIndexPtr() + c.outerSize() + 1);
  return py::make_tuple(py::array(py::cast(data)), py::array(py::cast(indices)), py::array(py::cast(indptr)),
                        py::make_tuple(c.rows(), c.cols()));
}

}  // namespace

PYBIND11_MODULE(_ssmkit, m) {
  m.doc() = "ssmkit: spectral submanifolds of large finite-element models and periodic control (C++ core)";
  m.attr("__version__") = ssmkit::version();
  static py::exception<ssmkit::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ssmkit::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    } catch (const PythonInterrupt&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });

  m.def(
      "run_ssm",
      [](const std::string& config, const std::vector<std::string>& overrides, const std::string& out, bool plots) {
        cli::SsmJobArguments a;
        a.config = config;
        a.overrides = overrides;
        a.out = out;
        a.plots = plots;
        a.ranks = 1;
        return run_job([&] { return cli::run_ssm_job(a, std::cerr); });
      },
      py::arg("config"), py::arg("overrides") = std::vector<std::string>{}, py::arg("out") = "ssmkit-ssm", py::arg("plots") = false,
      "The `ssmkit ssm` job: writes results.json (and CSV, VTU, PNG with plots) into `out` and returns "
      "results.json's text.");
  m.def(
      "run_control",
      [](const std::string& config, const std::vector<std::string>& overrides, const std::string& out, bool plots) {
        cli::ControlJobArguments a;
        a.config = config;
        a.overrides = overrides;
        a.out = out;
        a.plots = plots;
        return run_job([&] {
          std::ostringstream table;
          return cli::run_control_job(a, std::cerr, table);
        });
      },
      py::arg("config") = "", py::arg("overrides") = std::vector<std::string>{}, py::arg("out") = "ssmkit-control",
      py::arg("plots") = false,
      "The `ssmkit control` job (config '' = the embedded default): writes its files into `out` and returns "
      "results.json's text.");

  // The owner of the arrays Model.modes and System.modes return.
  py::class_<ssm::MechanicalSpectrum, std::shared_ptr<ssm::MechanicalSpectrum>>(m, "Spectrum")
      .def_property_readonly("method", [](const ssm::MechanicalSpectrum& s) { return s.method; });

  py::class_<MechanicalSystem, std::shared_ptr<MechanicalSystem>>(m, "System")
      .def(py::init(&make_system), py::arg("M"), py::arg("K"), py::arg("C") = std::nullopt, py::arg("rayleigh") = std::nullopt,
           py::arg("force") = py::none(), py::arg("tangent") = py::none(), py::arg("loads") = Eigen::MatrixXd(),
           py::arg("load_names") = std::vector<std::string>{},
           py::arg("outputs") = std::nullopt, py::arg("output_names") = std::vector<std::string>{}, py::arg("amplitude_scale") = 0.0,
           py::arg("force_step") = 0.0, py::arg("quadratic_indices") = Eigen::MatrixXi(), py::arg("quadratic_values") = Eigen::VectorXd(),
           py::arg("cubic_indices") = Eigen::MatrixXi(), py::arg("cubic_values") = Eigen::VectorXd())
      .def_property_readonly("dof", &MechanicalSystem::dof)
      .def("modes", [](const MechanicalSystem& self, int count) { return modes_of(self, count, "System.modes"); }, py::arg("count") = 10)
      .def_readonly("load_names", &MechanicalSystem::actuator_names)
      .def_readonly("output_names", &MechanicalSystem::output_names)
      .def("force_calls", [](const MechanicalSystem& s) {
        const auto* box = dynamic_cast<const BlackBoxForce*>(s.force.get());
        return box ? box->calls() : 0L;
      }, "Evaluations of the Python force so far (0 for a built force).")
      .def("force", [](const MechanicalSystem& s, const Eigen::VectorXd& x) {
        return force_at(s, x, "System.force", "system")(x);
      }, py::arg("x"))
      .def("tangent", [](const MechanicalSystem& s, const Eigen::VectorXd& x) {
        return force_at(s, x, "System.tangent", "system").tangent(x);
      }, py::arg("x"), "df/dx at x (scipy.sparse): the given tangent, else central differences over K's pattern.");

  m.def("_integrate_system", [](const std::shared_ptr<MechanicalSystem>& s, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                                 const Eigen::VectorXd& times, const py::object& forcing, double rtol, double atol) {
    return integrate_full_model(*s, x0, v0, times, forcing, rtol, atol);
  });
  m.def("_integrate_model", [](const Model& model, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0, const Eigen::VectorXd& times,
                                const py::object& forcing, double rtol, double atol) {
    return integrate_full_model(model.system(), x0, v0, times, forcing, rtol, atol);
  });
  // The study's arguments as ssm_study passes them (python/ssmkit/__init__.py): every key of StudyArguments.
  py::class_<python::StudyArguments>(m, "StudyArguments")
      .def(py::init<>())
      .def_readwrite("master_modes", &python::StudyArguments::master_modes)
      .def_readwrite("master_frequency_range", &python::StudyArguments::master_frequency_range)
      .def_readwrite("orders", &python::StudyArguments::orders)
      .def_readwrite("modes", &python::StudyArguments::modes)
      .def_readwrite("style", &python::StudyArguments::style)
      .def_readwrite("output", &python::StudyArguments::output)
      .def_readwrite("forcing", &python::StudyArguments::forcing)
      .def_readwrite("backbone_points", &python::StudyArguments::backbone_points)
      .def_readwrite("backbone_max_amplitude", &python::StudyArguments::backbone_max_amplitude)
      .def_readwrite("check_frequencies", &python::StudyArguments::check_frequencies)
      .def_readwrite("check_periods", &python::StudyArguments::check_periods)
      .def_readwrite("check_method", &python::StudyArguments::check_method)
      .def_readwrite("free_decay", &python::StudyArguments::free_decay)
      .def_readwrite("modulation_cycles", &python::StudyArguments::modulation_cycles);
  m.def("_study_model", [](const Model& model, const python::StudyArguments& arguments) {
    // The study keeps its own copy of the system: the model may go first.
    return python::run_study(std::make_shared<MechanicalSystem>(model.system()), arguments);
  });
  m.def("_study_system", [](const std::shared_ptr<MechanicalSystem>& system, const python::StudyArguments& arguments) {
    return python::run_study(system, arguments);
  });
  python::bind_study(m);

  python::bind_control(m);
  m.def("_control_model", [](const Model& model, const python::ControlArguments& arguments) {
    return python::run_control_study(std::make_shared<MechanicalSystem>(model.system()), arguments, python::stage_checkpoint);
  });
  m.def("_control_system", [](const std::shared_ptr<MechanicalSystem>& system, const python::ControlArguments& arguments) {
    return python::run_control_study(system, arguments, python::stage_checkpoint);
  });

  py::class_<Model>(m, "Model")
      .def(py::init<const std::string&, const std::vector<std::string>&>(), py::arg("config"),
           py::arg("overrides") = std::vector<std::string>{}, py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("config", &Model::config)
      .def_property_readonly("ssm_arguments", [](const Model& self) { return ssm_arguments(self.tree()); })
      .def_property_readonly("control_arguments", [](const Model& self) { return control_arguments(self.tree()); })
      .def_property_readonly("description", &Model::description)
      .def_property_readonly("element", &Model::element)
      .def_property_readonly("setup_seconds", &Model::setup_seconds)
      .def_property_readonly("dof", [](const Model& self) { return self.system().dof(); })
      .def_property_readonly("mass_csc", [](const Model& self) { return csc(self.system().M); })
      .def_property_readonly("stiffness_csc", [](const Model& self) { return csc(self.system().K); })
      .def_property_readonly("damping_csc", [](const Model& self) { return csc(self.system().C); })
      .def_property_readonly("outputs_csc", [](const Model& self) { return csc(self.system().outputs); })
      .def_property_readonly("loads", [](const Model& self) { return Eigen::MatrixXd(self.system().actuators); })
      .def_property_readonly("load_names", [](const Model& self) { return self.system().actuator_names; })
      .def_property_readonly("output_names", [](const Model& self) { return self.system().output_names; })
      .def("force", [](const Model& self, const Eigen::VectorXd& x) {
        return force_at(self.system(), x, "Model.force", "model")(x);
      }, py::arg("x"), "The nonlinear internal force f(x) (numpy array of N).")
      .def("tangent", [](const Model& self, const Eigen::VectorXd& x) {
        return force_at(self.system(), x, "Model.tangent", "model").tangent(x);
      }, py::arg("x"), "df/dx at x of the nonlinear force (scipy.sparse.csc_matrix N x N).")
      .def("modes", [](const Model& self, int count) { return modes_of(self.system(), count, "Model.modes"); }, py::arg("count") = 10,
           "The slowest modes: frequencies, damping ratios, eigenvalues, shapes (views of the spectrum).");
}
