"""Bad input from Python: a clear ssmkit.Error naming the call (and the DOF where there is one),
never a crash, nothing half-written, the interpreter and the package usable afterwards.

Forces given by callable (ssmkit.System) and by shared-library plugin (a user's model config
naming tests/plugins/chain_force.c's functions: SSMKIT_TEST_FORCE_PLUGIN).
"""
import json
import os

import numpy as np
import pytest
import scipy.sparse as sp

import ssmkit
from reference import BEAM, OUTPUT, chain_force, write_chain

PLUGIN = os.environ["SSMKIT_TEST_FORCE_PLUGIN"]


@pytest.fixture(scope="module")
def beam():
    return ssmkit.load_model(BEAM)


def test_config_errors_carry_the_tools_message(beam):
    with pytest.raises(ssmkit.Error, match="mesh.elements"):
        ssmkit.load_model(BEAM, overrides={"mesh.elements": -3})
    with pytest.raises(ssmkit.Error, match="no_such_key"):
        ssmkit.run_ssm(BEAM, overrides={"ssm.no_such_key": 1}, out=os.path.join(OUTPUT, "python-bad"))
    with pytest.raises(ssmkit.Error, match="no-such-config.yaml"):
        ssmkit.load_model(os.path.join(OUTPUT, "no-such-config.yaml"))
    with pytest.raises(ssmkit.Error, match="count"):
        beam.modes(0)
    with pytest.raises(ssmkit.Error, match="output = no_such_output"):
        ssmkit.ssm_study(beam, output="no_such_output")
    with pytest.raises(ssmkit.Error, match=r"validation\['frequency'\]"):
        ssmkit.ssm_study(beam, validation={"frequency": 1})
    with pytest.raises(ssmkit.Error, match="forcing key = amplitude"):
        ssmkit.ssm_study(beam, forcing={"amplitude": 1.0})
    with pytest.raises(ssmkit.Error, match=r"validation\['method'\] = newton: one of auto, shooting, periods"):
        ssmkit.ssm_study(beam, orders=[3], forcing={"eps": 5e-4}, validation={"method": "newton"})
    with pytest.raises(ssmkit.Error, match="FullModelCheckOptions.modulation_cycles = -1: 0..100 cycles"):
        ssmkit.ssm_study(beam, orders=[3], forcing={"eps": 5e-4}, validation={"modulation_cycles": -1})
    with pytest.raises(ssmkit.Error, match="forcing.nonautonomous_order = 5"):
        ssmkit.ssm_study(beam, orders=[3, 5], forcing={"eps": 5e-4, "nonautonomous_order": 5})
    with pytest.raises(ssmkit.Error, match="ssm_study: orders"):
        ssmkit.ssm_study(beam, orders=[])
    with pytest.raises(ssmkit.Error, match="displacement_at: p"):
        ssmkit.ssm_study(beam, orders=[3], validation={"frequencies": 0, "free_decay": False}).displacement_at([1e-3])


def system_with(beam, force, **kw):
    return ssmkit.System(beam.M, beam.K, force=force, **kw)


def test_a_python_force_that_raises_is_an_error_naming_the_call(beam):
    def broken(x):
        if np.abs(x).max() > 1.0:
            raise ValueError("element 7 inverted")
        return beam.force(x)

    with pytest.raises(ssmkit.Error, match=r"System.force \(a Python callable\): call \d+ failed: .*element 7 inverted"):
        system_with(beam, broken, force_step=10.0)
    # Raised later, inside a study: the same error, and nothing of the study is left behind.
    calls = {"n": 0}

    def fails_later(x):
        calls["n"] += 1
        if calls["n"] > 40:
            raise ValueError("the solver of the user's FE code diverged")
        return beam.force(x)

    system = system_with(beam, fails_later, rayleigh=(0.0, 1.4285714285714286e-4), outputs=beam.outputs, amplitude_scale=1e-3)
    with pytest.raises(ssmkit.Error, match=r"call 41 failed: .*diverged"):
        ssmkit.ssm_study(system, orders=[3, 5], validation={"frequencies": 0, "free_decay": False})


def test_a_python_force_of_the_wrong_size_or_type_is_an_error(beam):
    n = beam.dof
    with pytest.raises(ssmkit.Error, match=f"an array of shape \\(3,\\): an array of N = {n} floats"):
        system_with(beam, lambda x: x[:3] ** 2)
    with pytest.raises(ssmkit.Error, match=f"an array of shape \\({n}, 1\\)"):
        system_with(beam, lambda x: beam.force(x)[:, None])
    with pytest.raises(ssmkit.Error, match="a value that is not an array"):
        system_with(beam, lambda x: "forces")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_python_force_returning_nan_or_inf_names_the_call_and_the_dof(beam, bad):
    def force(x):
        f = beam.force(x)
        if np.abs(x).max() > 0:
            f[11] = bad
        return f

    with pytest.raises(ssmkit.Error, match=f"call \\d+ = f at DOF 11 = {'-' if bad < 0 else ''}{'nan' if np.isnan(bad) else 'inf'}"):
        system_with(beam, force)


def test_a_force_that_is_not_zero_at_zero_or_has_a_linear_part_names_the_dof(beam):
    offset = np.zeros(beam.dof)
    offset[7] = 1e-3

    with pytest.raises(ssmkit.Error, match=r"f\(0\) = max \|f_i\(0\)\| = .* at DOF 7 .*the nonlinear part of the internal force only"):
        system_with(beam, lambda x: beam.force(x) + offset)
    # The full internal force K x + f(x) given instead of f: its linear part is K, along every DOF.
    with pytest.raises(ssmkit.Error, match=r"linear part = .* % of \|K u\|.*\(largest at DOF \d+\): .*F\(x\) - K x"):
        system_with(beam, lambda x: beam.force(x) + beam.K @ x)
    # A linear part in one row only (the stiffest DOF's, so that it is not below the check's 1e-4 of |K u|): that DOF is named.
    stiffest = int(np.argmax(beam.K.diagonal()))
    row = np.zeros(beam.dof)
    row[stiffest] = 1.0
    with pytest.raises(ssmkit.Error, match=f"largest at DOF {stiffest}\\)"):
        system_with(beam, lambda x: beam.force(x) + row * (beam.K @ x))


def test_a_forcing_callable_that_fails_is_an_error_naming_the_time_and_the_dof():
    system = ssmkit.System(sp.identity(2, format="csc"), sp.diags([1.0, 4.0], format="csc"))
    times = np.linspace(0.0, 1.0, 11)

    def nan_late(t):
        return np.array([np.cos(t), np.nan if t > 0.5 else 0.0])

    with pytest.raises(ssmkit.Error, match=r"forcing\(t\) at t = 0\.5\d*, call \d+ = g at DOF 1 = nan: finite values"):
        ssmkit.integrate(system, [0, 0], [0, 0], times, forcing=nan_late)
    with pytest.raises(ssmkit.Error, match=r"forcing\(t\) at t = 0, call 1 failed: .*ZeroDivisionError"):
        ssmkit.integrate(system, [0, 0], [0, 0], times, forcing=lambda t: 1 / 0)
    with pytest.raises(ssmkit.Error, match=r"an array of shape \(3,\): an array of N = 2 floats"):
        ssmkit.integrate(system, [0, 0], [0, 0], times, forcing=lambda t: np.zeros(3))
    with pytest.raises(ssmkit.Error, match="integrate: x0, v0"):
        ssmkit.integrate(system, [0, 0, 0], [0, 0], times)


def test_a_wrong_tangent_is_an_error_naming_the_dof(beam):
    kw = {"force": beam.force}
    with pytest.raises(ssmkit.Error, match=r"System.tangent = df/dx\(x\) v = .* at DOF \d+ where the force's central difference gives"):
        ssmkit.System(beam.M, beam.K, tangent=lambda x: 2 * beam.tangent(x), **kw)
    # The full tangent K + df/dx instead of df/dx.
    with pytest.raises(ssmkit.Error, match="K not included"):
        ssmkit.System(beam.M, beam.K, tangent=lambda x: beam.K + beam.tangent(x), **kw)
    with pytest.raises(ssmkit.Error, match=r"System.tangent\(x\): shape = 3 x 3"):
        ssmkit.System(beam.M, beam.K, tangent=lambda x: np.eye(3), **kw)
    with pytest.raises(ssmkit.Error, match=r"df/dx\(\d+, \d+\) = nan"):
        ssmkit.System(beam.M, beam.K, tangent=lambda x: beam.tangent(x) * np.nan, **kw)
    with pytest.raises(ssmkit.Error, match=r"System.tangent\(x\) failed: .*RuntimeError: no Jacobian"):
        ssmkit.System(beam.M, beam.K, tangent=lambda x: (_ for _ in ()).throw(RuntimeError("no Jacobian")), **kw)
    with pytest.raises(ssmkit.Error, match="tangent = given without a force"):
        ssmkit.System(beam.M, beam.K, tangent=beam.tangent)


def test_a_plugin_force_is_the_python_force_it_implements():
    n = 10
    config = write_chain(os.path.join(OUTPUT, "python-plugin-chain"), n, f"{{plugin: {PLUGIN}, symbol: chain_force}}")
    model = ssmkit.load_model(config)
    x = np.linspace(-0.1, 0.2, n)
    np.testing.assert_allclose(model.force(x), chain_force(x), rtol=1e-14, atol=1e-14 * np.abs(chain_force(x)).max())
    system = ssmkit.System(model.M, model.K, rayleigh=(0.0, 0.02), force=chain_force, loads=model.loads, outputs=model.outputs)
    no_check = {"frequencies": 0, "free_decay": False}
    by_plugin = ssmkit.ssm_study(model, orders=[3, 5], validation=no_check)
    by_callable = ssmkit.ssm_study(system, orders=[3, 5], validation=no_check)
    # One cubic force two ways, both through their evaluations only: the same gamma to rounding.
    np.testing.assert_allclose(by_plugin.gamma, by_callable.gamma, rtol=1e-10)


def test_bad_plugins_are_errors_naming_the_library_the_symbol_or_the_call():
    folder = os.path.join(OUTPUT, "python-plugin-bad")
    with pytest.raises(ssmkit.Error, match=r"model.force: plugin = .*nowhere/libpart.so.*a loadable shared library"):
        ssmkit.load_model(write_chain(folder, 6, "{plugin: nowhere/libpart.so, symbol: part_force}"))
    with pytest.raises(ssmkit.Error, match="symbol = no_such_force: a function of"):
        ssmkit.load_model(write_chain(folder, 6, f"{{plugin: {PLUGIN}, symbol: no_such_force}}"))
    with pytest.raises(ssmkit.Error, match="linear part"):
        ssmkit.load_model(write_chain(folder, 6, f"{{plugin: {PLUGIN}, symbol: chain_force_with_linear_part}}"))
    # A routine that fails at a large displacement: loads, then names the call and its return code.
    model = ssmkit.load_model(write_chain(folder, 6, f"{{plugin: {PLUGIN}, symbol: chain_force_failing}}"))
    with pytest.raises(ssmkit.Error, match=r"call \d+ .*chain_force_failing returned 7"):
        model.force(np.full(6, 2.0))
    np.testing.assert_allclose(model.force(np.full(6, 0.1)), chain_force(np.full(6, 0.1)), rtol=1e-14)  # still usable


def test_a_job_stopped_by_a_failing_plugin_leaves_only_whole_files():
    # The failing routine reached inside `ssmkit ssm` after its SSM stage wrote results.json (the
    # reduced dynamics evaluate the force on the SSM at amplitudes past |x_0| = 1): the job stops
    # with the error, and what it had finished (results.json, marked incomplete) is whole JSON,
    # never a half-written file.
    n = 6
    folder = os.path.join(OUTPUT, "python-plugin-job")
    config = write_chain(folder, n, f"{{plugin: {PLUGIN}, symbol: chain_force_failing}}")
    with open(config, "a") as f:
        f.write("ssm:\n  orders: [3]\n  forcing: {load: tip, eps: 50.0, omega_range: [0.9, 1.1]}\n"
                "  validation: {frequencies: 1, periods: 4, free_decay: false}\n")
    out = os.path.join(OUTPUT, "python-plugin-job-out")
    with pytest.raises(ssmkit.Error, match="chain_force_failing returned 7"):
        ssmkit.run_ssm(config, out=out)
    files = sorted(os.listdir(out))
    assert "results.json" in files
    with open(os.path.join(out, "results.json")) as f:
        assert json.load(f)["complete"] is False
    assert not [name for name in files if name.startswith(".") or name.endswith((".tmp", ".part"))], files
