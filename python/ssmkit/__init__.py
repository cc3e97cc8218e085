"""ssmkit from Python: spectral submanifolds of large finite-element models and periodic control.

The C++ library does the work (the GIL is released while it runs); this package returns numpy
arrays, scipy.sparse matrices and the same dict the command-line tool writes as results.json.

    import ssmkit
    results = ssmkit.run_ssm("data/configs/ssmtool-vonkarman-beam.yaml", out="out/beam-ssm")  # the job

    model = ssmkit.load_model("data/configs/ssmtool-vonkarman-beam.yaml", overrides={"mesh.elements": 40})
    model.K                      # scipy.sparse.csc_matrix, the free-DOF stiffness
    study = ssmkit.ssm_study(model, **model.ssm_arguments)   # the library calls, as `ssmkit ssm` runs them
    study.backbone["frequency_rad_s"], study.frc["amplitude"], study.W   # numpy (W: a view, no copy)

    system = ssmkit.System(M, K, rayleigh=(a, b), force=f, tangent=df, loads=B, outputs=H)  # from arrays
    control = ssmkit.control_study(model, **model.control_arguments)  # periodic tracking control

Errors of bad input raise ssmkit.Error with the tool's message (file, line, key; the call and the
DOF of a user's force); Ctrl-C raises KeyboardInterrupt at the next stage boundary (a job keeps
its finished files).
"""
from __future__ import annotations

import json as _json
from typing import Any, Mapping, Sequence, Union

import numpy as _np

from ._ssmkit import Error, __version__  # noqa: F401
from . import _ssmkit

__all__ = ["Error", "Model", "System", "Study", "ControlStudy", "integrate", "load_model", "ssm_study", "control_study", "run_ssm",
           "run_control", "__version__"]

Overrides = Union[None, Mapping[str, Any], Sequence[str]]


def _forward(owner: str, name: str, doc: str = "") -> property:
    """A read-only property returning attribute `name` of the C++ object held in `owner` (no copy)."""
    return property(lambda self: getattr(getattr(self, owner), name), doc=doc or None)


def _override_strings(overrides: Overrides) -> list[str]:
    """{"mesh.elements": 40, "ssm.orders": [3, 5]} or ["mesh.elements=40"] -> the tool's --set strings."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        out = []
        for key, value in overrides.items():
            if isinstance(value, bool):
                text = "true" if value else "false"
            elif value is None:
                text = "null"
            elif isinstance(value, (list, tuple)):
                text = _json.dumps(list(value))
            else:
                text = str(value)
            out.append(f"{key}={text}")
        return out
    if isinstance(overrides, str):
        raise TypeError("overrides: a mapping {key: value} or a list of 'key=value' strings, not one string")
    return [str(o) for o in overrides]


def run_ssm(config: str, overrides: Overrides = None, out: str = "ssmkit-ssm", plots: bool = False) -> dict:
    """The `ssmkit ssm` job on a config: SSM, reduced dynamics, backbone, forced response, full-model check.

    Writes results.json, CSV (and VTU; PNG with plots=True) into `out` and returns results.json as a dict.
    """
    return _json.loads(_ssmkit.run_ssm(str(config), _override_strings(overrides), str(out), bool(plots)))


def run_control(config: str = "", overrides: Overrides = None, out: str = "ssmkit-control", plots: bool = False) -> dict:
    """The `ssmkit control` job (config '' = the embedded default): returns results.json as a dict."""
    return _json.loads(_ssmkit.run_control(str(config), _override_strings(overrides), str(out), bool(plots)))


def _csc(parts):
    import scipy.sparse

    data, indices, indptr, shape = parts
    return scipy.sparse.csc_matrix((data, indices, indptr), shape=shape)


class Model:
    """A finite-element model built from a config (or a user's model given by files)."""

    def __init__(self, config: str, overrides: Overrides = None):
        self._model = _ssmkit.Model(str(config), _override_strings(overrides))

    dof = _forward("_model", "dof", "Free degrees of freedom N.")

    @property
    def M(self):
        """Mass matrix (scipy.sparse.csc_matrix, N x N)."""
        return _csc(self._model.mass_csc)

    @property
    def K(self):
        """Stiffness matrix (scipy.sparse.csc_matrix, N x N)."""
        return _csc(self._model.stiffness_csc)

    @property
    def C(self):
        """Damping matrix (scipy.sparse.csc_matrix, N x N)."""
        return _csc(self._model.damping_csc)

    @property
    def outputs(self):
        """Output rows H (scipy.sparse.csc_matrix, outputs x N): y = H x."""
        return _csc(self._model.outputs_csc)

    @property
    def loads(self) -> _np.ndarray:
        """Load shapes (N x loads), one column per actuator of the config."""
        return self._model.loads

    load_names = _forward("_model", "load_names")
    output_names = _forward("_model", "output_names")
    description = _forward("_model", "description")

    def force(self, x) -> _np.ndarray:
        """The nonlinear internal force f(x) at the displacement x (N)."""
        return self._model.force(_np.asarray(x, dtype=float))

    def tangent(self, x):
        """df/dx(x) of the nonlinear force (scipy.sparse.csc_matrix, N x N)."""
        return self._model.tangent(_np.asarray(x, dtype=float))

    def modes(self, count: int = 10) -> dict:
        """The `count` slowest modes: frequencies_rad_s, damping_ratios, eigenvalues, shapes (N x count, the
        undamped M-orthonormal shapes), vectors (N x eigenvalues, complex): read-only views of the spectrum
        the C++ side computed (no copy; each array's base keeps it alive)."""
        return self._model.modes(int(count))

    control_arguments = _forward("_model", "control_arguments",
                                 "The config's `control:` section as control_study's keyword arguments (an Error without one).")
    ssm_arguments = _forward("_model", "ssm_arguments",
                             "The config's `ssm:` section as ssm_study's keyword arguments (defaults where a key is missing).")

    def __repr__(self) -> str:
        return f"ssmkit.Model({self._model.config!r}: {self.description}, {self.dof} free DOF)"


def load_model(config: str, overrides: Overrides = None) -> Model:
    """The model of a config file (built elements or a user's model's files), overrides as for --set."""
    return Model(config, overrides)


def _merge(into: dict, part: dict) -> None:
    """A stage's keys into the results: objects key by key (timings), anything else replaced."""
    for key, value in part.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


def _canonical_csc(a):
    """Canonical CSC (sorted, summed duplicates) of a scipy.sparse matrix or dense array: the C++ side maps
    the arrays as they are."""
    import scipy.sparse

    if a is None:
        return None
    m = scipy.sparse.csc_matrix(a, dtype=float)
    m.sum_duplicates()
    m.sort_indices()
    return m


def _coo(name: str, entries, indices: int):
    """COO tensor entries given as a tuple of arrays (i, j, k[, l], value) or an (nnz, indices + 1)
    array: (int32 indices nnz x indices, float values)."""
    if entries is None:
        return _np.zeros((0, indices), dtype=_np.int32), _np.zeros(0)
    if isinstance(entries, (tuple, list)):
        if len(entries) != indices + 1:
            raise Error(f"System: {name} = {len(entries)} arrays: {indices} index arrays and the values")
        columns = [_np.asarray(e).ravel() for e in entries]
    else:
        table = _np.asarray(entries)
        if table.ndim != 2 or table.shape[1] != indices + 1:
            raise Error(f"System: {name} = an array of shape {table.shape}: (nnz, {indices + 1}) rows of indices and value")
        columns = list(table.T)
    index = _np.column_stack(columns[:indices]) if len(columns[0]) else _np.zeros((0, indices))
    if not _np.array_equal(index, _np.round(index)):
        raise Error(f"System: {name} indices: integers (0-based DOF)")
    return _np.ascontiguousarray(index, dtype=_np.int32), _np.asarray(columns[indices], dtype=float)


def _by_dof(n: int, given, names, what: str):
    """loads (N x m, columns) or outputs (o x N, rows) given as {name: DOF index (a unit entry) or an
    N-vector}: the matrix and the names; anything else is passed on with `names`."""
    if not isinstance(given, Mapping):
        return given, list(names)
    columns = []
    for name, value in given.items():
        if _np.isscalar(value):
            dof = int(value)
            if not 0 <= dof < n:
                raise Error(f"System: {what}['{name}'] = {value}: a DOF index 0..{n - 1}")
            v = _np.zeros(n)
            v[dof] = 1.0
        else:
            v = _np.asarray(value, dtype=float).ravel()
            if v.size != n:
                raise Error(f"System: {what}['{name}'] = a vector of {v.size}: N = {n} values")
        columns.append(v)
    matrix = _np.column_stack(columns) if columns else _np.zeros((n, 0))
    return (matrix if what == "loads" else matrix.T), list(given)


class System:
    """A mechanical system M x'' + C x' + K x + f(x) = loads u(t), y = outputs x, from arrays.

    M, K (and C) are scipy.sparse matrices (or dense arrays), N x N; `rayleigh=(alpha, beta)` gives
    C = alpha M + beta K exactly instead. The nonlinear force is one of
      - `force`, a Python callable x -> f(x), the NONLINEAR part of the internal force only (f(0) = 0,
        no linear part; both checked here): the SSM uses nothing but its evaluations
        (core/black_box_force.hpp: exact for forces cubic in x). `tangent` (optional) is a callable
        x -> df/dx(x) (a scipy.sparse matrix or dense array, N x N) for the full-model runs' Newton
        steps, checked here against a central difference of `force`; without it the full-model runs
        difference the force over K's pattern;
      - `quadratic=(i, j, k, value)` and/or `cubic=(i, j, k, l, value)`: coefficient tensors in COO
        (0-based; f_i = sum T2_ijk x_j x_k + sum T3_ijkl x_j x_k x_l over all index orders, one entry per
        canonical tuple j <= k (<= l) holding the symmetric tensor's value; duplicates summed), or
        (nnz, 4) / (nnz, 5) arrays of the same columns.
    `loads` is N x m (dense) or {name: DOF index or N-vector}; `outputs` o x N (sparse or dense) or
    {name: DOF index}. A callable that raises, returns the wrong shape, NaN or Inf stops the call
    with an ssmkit.Error naming the callable, the call and the DOF.
    """

    def __init__(self, M, K, C=None, rayleigh=None, force=None, loads=None, load_names=(), outputs=None, output_names=(),
                 amplitude_scale=0.0, force_step=0.0, tangent=None, quadratic=None, cubic=None):
        n = M.shape[0]
        loads, load_names = _by_dof(n, loads, load_names, "loads")
        outputs, output_names = _by_dof(n, outputs, output_names, "outputs")
        loads = _np.zeros((n, 0)) if loads is None else _np.asarray(loads, dtype=float).reshape(n, -1)
        # The counter apart from self: a closure over self, held by the C++ force, would be a cycle
        # through C++ that Python's collector cannot see.
        calls = self._tangent_calls = [0]
        wrapped = None
        if tangent is not None:
            def wrapped(x):
                calls[0] += 1
                return _canonical_csc(tangent(x))
        qi, qv = _coo("quadratic", quadratic, 3)
        ci, cv = _coo("cubic", cubic, 4)
        self._system = _ssmkit.System(_canonical_csc(M), _canonical_csc(K), _canonical_csc(C),
                                      None if rayleigh is None else tuple(map(float, rayleigh)), force, wrapped, loads,
                                      list(load_names), _canonical_csc(outputs), list(output_names), float(amplitude_scale),
                                      float(force_step), qi, qv, ci, cv)

    dof = _forward("_system", "dof")
    load_names = _forward("_system", "load_names")
    output_names = _forward("_system", "output_names")

    @property
    def force_calls(self) -> int:
        """Evaluations of the Python force so far."""
        return self._system.force_calls()

    def force(self, x) -> _np.ndarray:
        """The nonlinear force f(x) (N)."""
        return self._system.force(_np.asarray(x, dtype=float))

    @property
    def tangent_calls(self) -> int:
        """Calls of the given tangent so far (the check at construction included)."""
        return self._tangent_calls[0]

    def tangent(self, x):
        """df/dx(x) of the force (scipy.sparse.csc_matrix): the given tangent, else central differences
        over K's pattern (the full-model runs' tangent)."""
        return self._system.tangent(_np.asarray(x, dtype=float))

    def modes(self, count: int = 10) -> dict:
        """The `count` slowest modes, as Model.modes."""
        return self._system.modes(int(count))


class Study:
    """The SSM study of a model or system (ssm_study).

    `results` is the dict `ssmkit ssm` writes as results.json (spectrum, SSM, reduced dynamics,
    backbone, forced response, full-model check). The same results as numpy: every table is a dict
    of columns named by results.json's keys, one row per point of every reported order (`order` is
    a column: ``t["amplitude"][t["order"] == 7]`` is results["backbone_by_order"]["7"]'s amplitudes).
    The SSM's coefficients (W, V, R, master_vectors) and the spectrum's shapes are read-only views
    of the study's own memory, no copy; an array keeps the study alive (its `.base`).
    """

    def __init__(self, run):
        self._run = run
        self.results: dict = {}
        for part in run.json:
            _merge(self.results, _json.loads(part))

    @property
    def order(self) -> int:
        """The SSM's (highest) order."""
        return self._run.order

    dimension = _forward("_run", "dimension", "The SSM's dimension d (2 per master mode).")
    master_eigenvalues = _forward("_run", "master_eigenvalues")
    W = _forward("_run", "W", "The displacement coefficients w_m (N x len(exponents), complex): W(p) = sum_m w_m p^m (a view).")
    V = _forward("_run", "V", "The velocity coefficients u_m (N x len(exponents), complex): V(p) = sum_m u_m p^m (a view).")
    R = _forward("_run", "R", "The reduced dynamics' coefficients R_m (d x len(exponents), complex): p' = sum_m R_m p^m "
                              "(a view).")
    exponents = _forward("_run", "exponents",
                         "The multi-indices m (len x d, int) of the columns of W, V and R, over (q_1, conj q_1, q_2, ...).")
    master_vectors = _forward("_run", "master_vectors", "The master eigenvectors phi_j (N x d, complex; a view).")
    spectrum = _forward("_run", "spectrum",
                        """eigenvalues, natural_frequencies_rad_s, damping_ratios, shapes (N x modes), vectors
        (N x eigenvalues) of every computed mode (views), master_modes (1-based).""")
    multimode = _forward("_run", "multimode", "A 2m-D SSM of m >= 2 master pairs (its tables carry every output and master pair).")
    output_names = _forward("_run", "output_names",
                            "The outputs of the `amplitudes` columns (multimode), else the system's outputs.")
    backbone = _forward("_run", "backbone",
                        """2-D SSM: order, amplitude (at the study's output), frequency_rad_s, damping, rho.
        2m-D: order, branch, frequency_rad_s, amplitude, amplitudes (points x outputs), master_amplitudes
        (points x pairs), family (list of str).""")
    frc = _forward("_run", "frc",
                   """The forced response. 2-D SSM: order, omega_rad_s, amplitude, stable, branch, rho, trusted.
        2m-D: order, omega_rad_s, amplitude (at the study's output), stable, branch, amplitudes (points x
        outputs), master_amplitudes, modal_amplitudes (points x pairs), states (points x 2m), decay. Both, on the
        continuation paths: harmonics (points x outputs x (H + 1), complex: y_r(t) = Re sum_h C[r, h] e^{i h Omega t},
        C[r, 0] the mean; NaN for a point without them, the level-set sweep's).""")
    bifurcations = _forward("_run", "bifurcations",
                            """Folds, Hopf and branch points of a 2m-D SSM's forced response: type (list), order,
        branch, segment, omega_rad_s, amplitude, frequency_rad_s (Hopf: the modulation's; else 0).""")
    invariance_residual = _forward("_run", "invariance_residual",
                                   "order, rho, amplitude, relative_residual: the invariance residual on the full model "
                                   "along the backbone.")
    reduced_dynamics = _forward("_run", "reduced_dynamics",
                                "Every nonzero coefficient of R: row, exponents (k x d), coefficient (complex).")
    gamma = _forward("_run", "gamma", "The normal form's gamma_k (complex; 2-D normal-form SSMs).")
    output_coefficients = _forward("_run", "output_coefficients",
                                   "Y_m = h^T w_m at the study's output over the exponents (complex).")
    validation = _forward("_run", "validation",
                          """The full-model check: forced_steady_states (columns as results.json's validation),
        free_decay {times, full, rom (views), rho0, relative_rms_error, ...}; None for a system without outputs.""")

    def displacement_at(self, p, order: int = 0) -> _np.ndarray:
        """W(p) (N): the SSM's displacement at the reduced coordinates p (real for conjugate pairs)."""
        return self._run.displacement_at(_np.asarray(p, dtype=complex), int(order))

    def velocity_at(self, p, order: int = 0) -> _np.ndarray:
        """V(p) (N): the SSM's velocity at p."""
        return self._run.velocity_at(_np.asarray(p, dtype=complex), int(order))

    def reduced_at(self, p, order: int = 0) -> _np.ndarray:
        """R(p): the reduced vector field p' = R(p)."""
        return self._run.reduced_at(_np.asarray(p, dtype=complex), int(order))


def _index(names, value, what: str) -> int:
    """A row/column given by index or by name."""
    if isinstance(value, str):
        if value not in names:
            raise Error(f"{what} = {value}: one of {list(names)}")
        return list(names).index(value)
    return int(value)


def ssm_study(model, master_modes=(1,), orders=(3, 5, 7), modes: int = 10, style: str = "normal_form", output=0,
              forcing: Union[None, dict] = None, validation: Union[None, dict] = None, backbone: Union[None, dict] = None,
              master_frequency_range=None) -> Study:
    """The SSM study of `ssmkit ssm` on a Model (from a config) or a System (from arrays), as library calls.

    The arguments are the keys of a config's `ssm:` section (``ssm_study(model, **model.ssm_arguments)``
    runs what `ssmkit ssm` runs on the model's config). output: an output's index or name;
    forcing: {"load": index or name, "eps": ..., "harmonic": 1, "omega_range": (0.9, 1.1), "points": 2000,
    "nodes": 7 (Chebyshev nodes of the range where the O(eps) part is solved, 2..64), "nonautonomous_order": None (order - 1 at each order; 0: the p^0 forcing only)} (None: backbones only);
    validation: {"frequencies": 3, "periods": 10, "free_decay": True, "method": "auto" (shooting up to 100 DOF,
    periods beyond), "shooting" or "periods", "modulation_cycles": 5 (2m-D past a Hopf point: the full model on the
    ROM's modulated response for that many of its cycles; 0: from the unstable orbit)} (full-model checks; 0 / False: none);
    backbone: {"points": 60, "max_amplitude": 0 (the trusted domain's edge)};
    master_frequency_range: (low, high) rad/s, every computed mode in it as masters instead of master_modes.
    """
    if not isinstance(model, (Model, System)):
        raise TypeError("ssm_study: a ssmkit.Model or ssmkit.System")
    a = _ssmkit.StudyArguments()
    a.master_modes = [int(m) for m in master_modes]
    if master_frequency_range is not None:
        a.master_frequency_range = [float(f) for f in master_frequency_range]
    a.orders = [int(o) for o in orders]
    a.modes = int(modes)
    a.style = str(style)
    a.output = _index(model.output_names, output, "ssm_study: output")
    if forcing is not None:
        forcing = dict(forcing)
        if "load" in forcing:
            forcing["load"] = _index(model.load_names, forcing["load"], "ssm_study: forcing['load']")
        a.forcing = forcing
    b = _options("ssm_study: backbone", backbone, {"points": 60, "max_amplitude": 0.0})
    a.backbone_points, a.backbone_max_amplitude = int(b["points"]), float(b["max_amplitude"])
    v = _options("ssm_study: validation", validation,
                 {"frequencies": 3, "periods": 10, "free_decay": True, "method": "auto", "modulation_cycles": 5.0})
    a.check_frequencies, a.check_periods, a.free_decay = int(v["frequencies"]), int(v["periods"]), bool(v["free_decay"])
    a.check_method, a.modulation_cycles = str(v["method"]), float(v["modulation_cycles"])
    if isinstance(model, Model):
        study = Study(_ssmkit._study_model(model._model, a))
    else:
        study = Study(_ssmkit._study_system(model._system, a))
    study.results.update({"dof": model.dof, "orders": list(a.orders), "style": str(style)})
    return study


def _options(where: str, given, defaults: dict) -> dict:
    """A dict argument's keys over its defaults; an unknown key is an Error naming it."""
    out = dict(defaults)
    for key, value in dict(given or {}).items():
        if key not in defaults:
            raise Error(f"{where}['{key}'] = {value!r}: one of {', '.join(defaults)}")
        out[key] = value
    return out


class ControlStudy:
    """Periodic tracking control designed on the SSM (control_study).

    `results` is the dict `ssmkit control` writes as results.json (law, ROMs, every reference
    amplitude's two designs with their full-model checks). As numpy: `sweep` (sweep.csv's columns,
    one row per amplitude, NaN where a design was not checked) and `cases`: per amplitude
    {"reference_amplitude", "ssm", "linear"}, each design {"status", "coefficients", "orbit_start",
    "fit": {"times", "tracked", "control" (the ROM's periodic orbit)}, "full_model": {"times",
    "feedback" (outputs x samples), "observed" (the tracked output), "control", "rmse", "relative_rmse",
    "peak_control", ...}}; the series are read-only views of the run's memory (each keeps it alive).
    """

    def __init__(self, run):
        self._run = run
        self.results: dict = {}
        for part in run.json:
            _merge(self.results, _json.loads(part))

    omega = _forward("_run", "omega", "The law's and the references' Omega, rad/s.")

    @property
    def coefficient_names(self) -> list:
        """The law's coefficients in the order of each design's `coefficients`."""
        return self.results["coefficient_names"]

    sweep = _forward("_run", "sweep")
    cases = _forward("_run", "cases")


def control_study(model, actuator=0, feedback_displacements=(), feedback_velocities=(), tracked=0, master_modes=(1,),
                  ssm_order: int = 5, parametric_order: int = 3, modes: int = 10, threads: int = 0, damping_ratio: float = 0.05,
                  law: Union[None, dict] = None, reference: Union[None, dict] = None, fit: Union[None, dict] = None,
                  check: Union[None, dict] = None) -> ControlStudy:
    """The control study of `ssmkit control` on a Model or System, as library calls: the SSM of the
    masters to ssm_order, a Taylor-Fourier law designed on the SSM ROM and on the linear modal ROM
    for each reference A cos(Omega t), both checked on the full model in closed loop.

    The arguments are the keys of a config's `control:` section (``control_study(model,
    **model.control_arguments)`` runs what `ssmkit control` runs); outputs and the actuator by
    index or name. law: {"frequency": 0 (the reference's), "taylor_order": 1, "harmonics": [0, 1],
    "fit_gains": False, "gain_regularization": 0.01}; reference: {"frequency": 1.0 (x w_1),
    "amplitudes": [1e-3]}; fit: {"steps_per_period": 200, "periodicity_weight": 10, "effort_bound": 0,
    "effort_weight": 10, "max_iterations": 100}; check: {"periods": 20, "measure_periods": 3,
    "samples_per_period": 64, "relative_tolerance": 1e-7, "divergence_bound": 1.0}.
    """
    if not isinstance(model, (Model, System)):
        raise TypeError("control_study: a ssmkit.Model or ssmkit.System")
    law = _options("control_study: law", law, {"frequency": 0.0, "taylor_order": 1, "harmonics": [0, 1], "fit_gains": False,
                                               "gain_regularization": 0.01})
    reference = _options("control_study: reference", reference, {"frequency": 1.0, "amplitudes": [1e-3]})
    fit = _options("control_study: fit", fit, {"steps_per_period": 200, "periodicity_weight": 10.0, "effort_bound": 0.0,
                                               "effort_weight": 10.0, "max_iterations": 100})
    check = _options("control_study: check", check, {"periods": 20, "measure_periods": 3, "samples_per_period": 64,
                                                     "relative_tolerance": 1e-7, "divergence_bound": 1.0})
    if law["frequency"] and float(law["frequency"]) != float(reference["frequency"]):
        raise Error(f"control_study: law['frequency'] = {law['frequency']}: 0 or the reference's frequency "
                    f"{reference['frequency']} (the law cannot track a reference of another period)")
    a = _ssmkit.ControlArguments()
    outputs = model.output_names
    a.actuator = _index(model.load_names, actuator, "control_study: actuator")
    a.feedback_displacements = [_index(outputs, o, "control_study: feedback_displacements") for o in feedback_displacements]
    a.feedback_velocities = [_index(outputs, o, "control_study: feedback_velocities") for o in feedback_velocities]
    a.tracked = _index(outputs, tracked, "control_study: tracked")
    a.master_modes = [int(m) for m in master_modes]
    a.ssm_order, a.parametric_order, a.modes, a.threads = int(ssm_order), int(parametric_order), int(modes), int(threads)
    a.damping_ratio = float(damping_ratio)
    a.law_frequency = float(law["frequency"]) or float(reference["frequency"])
    a.taylor_order, a.harmonics = int(law["taylor_order"]), [int(h) for h in law["harmonics"]]
    a.fit_gains, a.gain_regularization = bool(law["fit_gains"]), float(law["gain_regularization"])
    a.amplitudes = [float(x) for x in reference["amplitudes"]]
    a.fit_steps_per_period, a.fit_periodicity_weight = int(fit["steps_per_period"]), float(fit["periodicity_weight"])
    a.fit_effort_bound, a.fit_effort_weight = float(fit["effort_bound"]), float(fit["effort_weight"])
    a.fit_max_iterations = int(fit["max_iterations"])
    a.check_periods, a.check_measure_periods = int(check["periods"]), int(check["measure_periods"])
    a.check_samples_per_period, a.check_relative_tolerance = int(check["samples_per_period"]), float(check["relative_tolerance"])
    a.check_divergence_bound = float(check["divergence_bound"])
    if isinstance(model, Model):
        run = _ssmkit._control_model(model._model, a)
    else:
        run = _ssmkit._control_system(model._system, a)
    study = ControlStudy(run)
    study.results.update({"dof": run.dof, "nnz": run.nnz, "ssm_order": a.ssm_order, "master_modes": list(a.master_modes)})
    _merge(study.results, {"timings": {"spectrum_s": run.spectrum_seconds, "ssm_s": run.ssm_seconds}})
    return study


def integrate(model, x0, v0, times, forcing=None, rtol: float = 1e-9, atol: float = 1e-12) -> dict:
    """The full model M x'' + C x' + K x + f(x) = forcing(t) from (x0, v0) by CVODE (BDF, Newton on the
    sparse tangent), sampled at `times`: {"times", "x" (N x len(times)), "v", "success", "message", ...}.
    `forcing` is a Python callable t -> array of N (None: free motion). x and v are numpy arrays over the
    integrator's own memory (no copy)."""
    args = (_np.asarray(x0, dtype=float), _np.asarray(v0, dtype=float), _np.asarray(times, dtype=float), forcing, float(rtol),
            float(atol))
    if isinstance(model, Model):
        return _ssmkit._integrate_model(model._model, *args)
    if isinstance(model, System):
        return _ssmkit._integrate_system(model._system, *args)
    raise TypeError("integrate: a ssmkit.Model or ssmkit.System")
