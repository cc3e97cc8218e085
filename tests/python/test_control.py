"""Periodic control design from Python (ssmkit.control_study) against `ssmkit control` and against
what its numpy series must satisfy: the law they record, the reference they track."""
import os
import re

import numpy as np
import pytest
import scipy.sparse as sp

import ssmkit
from reference import OUTPUT, SOURCE, compare, run_cli

CONFIG = os.path.join(SOURCE, "data/configs/vonkarman-beam-control.yaml")
# The shipped control config on a 60-element beam, one amplitude (4 mm: where the SSM design
# beats the linear one), 10 periods from rest: seconds instead of minutes.
SETS = ["mesh.elements=60", "control.reference.amplitudes=[0.004]", "control.check.periods=10"]
JOB_ONLY = {"config", "overrides", "element", "tracking_csv"}


@pytest.fixture(scope="module")
def runs():
    cli = run_cli("control", CONFIG, os.path.join(OUTPUT, "python-control-cli"), SETS)
    model = ssmkit.load_model(CONFIG, overrides=SETS)
    return cli, ssmkit.control_study(model, **model.control_arguments)


def test_control_study_gives_the_tools_results(runs):
    cli, study = runs
    compare({k: v for k, v in cli.items() if k not in JOB_ONLY}, study.results)
    # The numpy tables hold the same numbers.
    for k in ("reference_amplitude", "rmse_rel_ssm", "rmse_rel_linear"):
        np.testing.assert_allclose(study.sweep[k], cli[k], rtol=1e-9)
    for case, c in zip(study.cases, cli["cases"]):
        for rom in ("ssm", "linear"):
            np.testing.assert_allclose(case[rom]["coefficients"], c[rom]["coefficients"], rtol=0,
                                       atol=1e-9 * np.abs(c[rom]["coefficients"]).max())
            assert case[rom]["status"] == c[rom]["status"] == "ok"
            np.testing.assert_allclose(case[rom]["full_model"]["relative_rmse"], c[rom]["full_model"]["relative_rmse"], rtol=1e-9)


def law_basis(names, y, phi):
    """The law's monomial-harmonic terms named like "y1^1*sin(1*phi)" at outputs y (o x n), phases phi (n)."""
    terms = []
    for name in names:
        value = np.ones_like(phi)
        for factor in name.split("*", 1) if "phi" in name else [name]:
            if factor == "1":
                continue
            m = re.fullmatch(r"y(\d+)\^(\d+)", factor)
            if m:
                value = value * y[int(m.group(1))] ** int(m.group(2))
                continue
            m = re.fullmatch(r"(cos|sin)\((\d+)\*phi\)", factor)
            assert m, f"unexpected law term {name}"
            value = value * getattr(np, m.group(1))(int(m.group(2)) * phi)
        terms.append(value)
    return np.array(terms)


def test_the_full_models_series_are_the_closed_loop_under_the_designed_law(runs):
    _, study = runs
    omega = study.omega
    check = ssmkit.load_model(CONFIG, overrides=SETS).control_arguments["check"]
    case = study.cases[0]
    A = case["reference_amplitude"]
    for rom in ("ssm", "linear"):
        d = case[rom]
        full = d["full_model"]
        t, y, u = full["times"], full["feedback"], full["control"]
        assert y.shape == (2, len(t)) and u.shape == (1, len(t))
        # u(t_k) is the law with the design's coefficients at the fed-back outputs: the run used them.
        basis = law_basis(study.coefficient_names, y, omega * t)
        np.testing.assert_allclose(u[0], d["coefficients"] @ basis, rtol=0, atol=1e-12 * np.abs(u).max())
        # y1 is the tip velocity of y0's displacement: central differences at 64 samples a period
        # agree to (Omega dt)^2 / 6 = 1.6e-3 of the velocity's amplitude.
        dt = t[1] - t[0]
        velocity = (y[0, 2:] - y[0, :-2]) / (2 * dt)
        assert np.abs(velocity - y[1, 1:-1]).max() < 3e-3 * np.abs(y[1]).max()
        # The tracking RMSE of the observed tip against A cos(Omega t) over the measured periods.
        begin = (check["periods"] - check["measure_periods"]) * 2 * np.pi / omega
        window = t >= begin - 1e-12 * begin
        rmse = np.sqrt(np.mean((full["observed"][0, window] - A * np.cos(omega * t[window])) ** 2))
        np.testing.assert_allclose(rmse, full["rmse"], rtol=1e-9)
        np.testing.assert_allclose(full["rmse"] / A, full["relative_rmse"], rtol=1e-12)
        # The fit's periodic orbit on the ROM: its tracked output against the reference.
        fit = d["fit"]
        rom_rmse = np.sqrt(np.mean((fit["tracked"] - A * np.cos(omega * fit["times"])) ** 2)) / A
        np.testing.assert_allclose(rom_rmse, fit["rom_relative_rmse"], rtol=1e-6)
    # At 4 mm the SSM ROM's design tracks on the full model, the linear ROM's misses by several
    # times more (the beam's hardening the linear ROM does not see).
    assert study.sweep["rmse_rel_ssm"][0] < 0.05
    assert study.sweep["rmse_rel_linear"][0] > 3 * study.sweep["rmse_rel_ssm"][0]


def test_control_of_a_system_from_arrays_with_a_python_force():
    # A chain of 8 unit masses and springs (fixed at one end), a hardening spring k3 x^3 to ground at
    # the free end, 2 % damping of the first mode (Rayleigh); the law drives the free end and tracks
    # its displacement at A = 0.2, where k3 A^2 is 17 % of the first mode's stiffness.
    n = 8
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="csc")
    K[n - 1, n - 1] = 1.0
    M = sp.identity(n, format="csc")
    k3 = 0.05

    def force(x):
        f = np.zeros_like(x)
        f[-1] = k3 * x[-1] ** 3
        return f

    loads = np.zeros((n, 1))
    loads[-1, 0] = 1.0
    outputs = sp.csr_matrix(([1.0], ([0], [n - 1])), shape=(1, n))
    w1 = np.sqrt(np.linalg.eigvalsh(K.toarray())[0])
    system = ssmkit.System(M, K, rayleigh=(0.0, 2 * 0.02 / w1), force=force, loads=loads, load_names=["end"], outputs=outputs,
                           output_names=["x_end"], amplitude_scale=0.1)
    study = ssmkit.control_study(system, actuator="end", feedback_displacements=["x_end"], feedback_velocities=["x_end"],
                                 tracked="x_end", ssm_order=5, reference={"amplitudes": [0.2]},
                                 fit={"periodicity_weight": 1000.0}, check={"periods": 30, "relative_tolerance": 1e-8})
    case = study.cases[0]
    assert case["ssm"]["status"] == case["linear"]["status"] == "ok", (case["ssm"]["message"], case["linear"]["message"])
    assert system.force_calls > 0
    # The closed loop's 5 % damping leaves e^(-0.05 2 pi 27) = 2e-4 of the start's transient when
    # measuring begins: the full model's error is the ROM's. Measured: 0.21 % for the SSM design (its
    # O(5) ROM misses by 0.14 % on itself), 7.3 % for the linear design, which ignores the hardening.
    assert study.sweep["rmse_rel_ssm"][0] < 0.01
    assert study.sweep["rmse_rel_linear"][0] > 10 * study.sweep["rmse_rel_ssm"][0]


def test_bad_control_arguments_name_the_key():
    model = ssmkit.load_model(CONFIG, overrides=SETS)
    arguments = model.control_arguments
    with pytest.raises(ssmkit.Error, match="tracked = no_such_output"):
        ssmkit.control_study(model, **dict(arguments, tracked="no_such_output"))
    with pytest.raises(ssmkit.Error, match=r"check\['period'\]"):
        ssmkit.control_study(model, **dict(arguments, check={"period": 3}))
    with pytest.raises(ssmkit.Error, match="measure_periods"):
        ssmkit.control_study(model, **dict(arguments, check=dict(arguments["check"], measure_periods=10)))
    with pytest.raises(ssmkit.Error, match="control"):
        _ = ssmkit.load_model(os.path.join(SOURCE, "data/configs/ssmtool-vonkarman-beam.yaml")).control_arguments
