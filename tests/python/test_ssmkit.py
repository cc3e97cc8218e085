"""The Python package against the command-line tool and against independent references.

Run by CTest (tests/CMakeLists.txt: python.test_*, one entry per file) with PYTHONPATH on
build/python and SSMKIT_CLI, SSMKIT_SOURCE_DIR, SSMKIT_TEST_OUTPUT_DIR in the environment.
"""
import ast
import inspect
import json
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
import scipy.linalg

import ssmkit

from reference import BEAM, OUTPUT, SOURCE


def test_model_matrices_and_modes_against_a_dense_eigen_solve():
    model = ssmkit.load_model(BEAM, overrides={"mesh.elements": 12})
    n = model.dof
    K, M = model.K.toarray(), model.M.toarray()
    assert K.shape == (n, n) and M.shape == (n, n)
    assert np.abs(K - K.T).max() <= 1e-12 * np.abs(K).max()
    # The independent reference: LAPACK's dense generalized symmetric eigenproblem on the same K, M.
    w = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True)[:6])
    modes = model.modes(6)
    # The dense solve's rounding is eps cond(K) ~ 1e-8 relative on the slowest frequencies of this
    # strip (cond K ~ 1e8 at 12 elements), the strain-form Lanczos's ~ eps sqrt(cond K).
    np.testing.assert_allclose(modes["frequencies_rad_s"], w, rtol=1e-7)
    phi = modes["shapes"]
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(6), atol=1e-10)  # M-orthonormal shapes
    assert model.loads.shape[0] == n and len(model.load_names) == model.loads.shape[1]
    assert model.outputs.shape == (len(model.output_names), n)


def test_force_is_a_cubic_polynomial_with_no_linear_part():
    model = ssmkit.load_model(BEAM)
    rng = np.random.default_rng(3)
    x = 1e-3 * rng.standard_normal(model.dof)
    f = model.force
    # f = f2 + f3: even and odd parts scale as 4 and 8 on doubling x, to rounding.
    even1, odd1 = f(x) + f(-x), f(x) - f(-x)
    even2, odd2 = f(2 * x) + f(-2 * x), f(2 * x) - f(-2 * x)
    np.testing.assert_allclose(even2, 4 * even1, rtol=0, atol=1e-9 * np.abs(even2).max())
    np.testing.assert_allclose(odd2, 8 * odd1, rtol=0, atol=1e-9 * np.abs(odd2).max())
    assert np.all(f(np.zeros(model.dof)) == 0)


def test_ctrl_c_raises_keyboard_interrupt_at_the_next_stage_and_keeps_python_handlers():
    # A job long enough that SIGINT after 0.3 s arrives before its end (assembly, spectrum and SSM
    # of 10,000 elements to O(7) take over a second even on a quiet fast machine); the job stops at
    # its next stage boundary (after the SSM), the partial results.json kept.
    out = os.path.join(OUTPUT, "python-interrupt")
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt, match="SIGINT received"):
        ssmkit.run_ssm(BEAM, overrides={"mesh.elements": 10000, "ssm.forcing": None}, out=out)
    timer.join()
    assert time.monotonic() - start > 0.3
    with open(os.path.join(out, "results.json")) as f:
        assert json.load(f)["complete"] is False  # what was finished is kept, marked incomplete
    # Python's own handler is back: the next SIGINT is Python's KeyboardInterrupt again.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ctrl_c_stops_a_library_call_at_its_next_stage():
    # ssm_study holds no tool handler: Python's own SIGINT handler sets its flag while the C++
    # stages run without the GIL, and the next stage boundary raises Python's KeyboardInterrupt.
    # 10,000 elements to O(7): the spectrum and the SSM take over a second, SIGINT comes at 0.3 s.
    model = ssmkit.load_model(BEAM, {"mesh.elements": 10000})
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ssmkit.ssm_study(model, orders=[7], validation={"frequencies": 0, "free_decay": False})
    timer.join()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    # The package is usable afterwards.
    assert ssmkit.load_model(BEAM).modes(1)["frequencies_rad_s"][0] > 0


def test_ctrl_c_inside_a_python_force_is_keyboard_interrupt_not_an_error():
    # The System's checks call the force about ten times (0.1 s each here) in the calling thread,
    # with no stage boundary in between: SIGINT at 0.3 s interrupts the callable itself, and the
    # KeyboardInterrupt raised there comes out as itself, not as an ssmkit.Error of a failed call.
    model = ssmkit.load_model(BEAM)

    def slow_force(x):
        time.sleep(0.1)
        return model.force(x)

    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ssmkit.System(model.M, model.K, force=slow_force)
    timer.join()


def test_example_beam_backbone_runs_and_draws_its_figure():
    out = os.path.join(OUTPUT, "python-example-beam")
    env = dict(os.environ)
    subprocess.run([os.sys.executable, os.path.join(SOURCE, "examples/python/beam_backbone.py"), out], check=True,
                   capture_output=True, env=env)
    png = os.path.join(out, "beam_backbone.png")
    assert os.path.getsize(png) > 10_000  # a drawn figure, not an empty canvas
    with open(os.path.join(out, "results.json")) as f:
        r = json.load(f)
    # The full model's forced steady states agree with the O(7) ROM (the tool's own check).
    assert all(v["relative_error"] < 0.01 for v in r["validation"]["forced_steady_states"] if v["inside_trusted_domain"])


def test_example_duffing_chain_reduces_a_python_model_and_checks_it_on_the_full_model():
    out = os.path.join(OUTPUT, "python-example-chain")
    run = subprocess.run([os.sys.executable, os.path.join(SOURCE, "examples/python/duffing_chain.py"), out], check=True,
                         capture_output=True, text=True)
    assert os.path.getsize(os.path.join(out, "duffing_chain.png")) > 10_000
    errors = [float(line.split("(")[-1].split("%")[0]) for line in run.stdout.splitlines() if "full model" in line]
    assert len(errors) == 3
    # O(7) SSM against 40 forcing periods of the full model (the transient decays by e^-4 there at
    # zeta = 0.015): the ROM is within 1 % at the peak and on both flanks.
    assert max(errors) < 1.0, run.stdout


def test_integrate_a_linear_oscillator_against_its_closed_form_with_a_python_forcing():
    # x'' + 2 zeta w x' + w^2 x = F cos(W t) from rest: the closed-form transient plus steady state.
    w, zeta, F, W = 2.0, 0.05, 0.3, 1.7
    import scipy.sparse as sp
    system = ssmkit.System(sp.csc_matrix([[1.0]]), sp.csc_matrix([[w * w]]), C=sp.csc_matrix([[2 * zeta * w]]), loads=np.ones((1, 1)))
    times = np.linspace(0.0, 20.0, 401)
    r = ssmkit.integrate(system, [0.0], [0.0], times, forcing=lambda t: np.array([F * np.cos(W * t)]), rtol=1e-10, atol=1e-13)
    assert r["success"], r["message"]
    # Steady state X cos(W t - phi) plus the homogeneous solution fitted to x(0) = v(0) = 0.
    H = 1.0 / complex(w * w - W * W, 2 * zeta * w * W)
    xp = (F * H * np.exp(1j * W * times)).real
    vp0 = (1j * W * F * H).real
    wd = w * np.sqrt(1 - zeta * zeta)
    a = -(F * H).real
    b = (-vp0 + zeta * w * a) / wd
    exact = xp + np.exp(-zeta * w * times) * (a * np.cos(wd * times) + b * np.sin(wd * times))
    # BDF at rtol 1e-10: the global error stays ~1e-8 of the amplitude over ~5 periods.
    assert np.abs(r["x"][0] - exact).max() < 1e-7 * np.abs(exact).max()
    # x and v are views of the integrator's one result (its states' top and bottom rows), not copies.
    assert not r["x"].flags["OWNDATA"] and not r["v"].flags["OWNDATA"]
    assert r["x"].base is r["v"].base is r["times"].base
    # The velocity is the displacement's derivative (central differences on dt = 0.05: (W dt)^2 / 6 ~ 1e-3).
    dt = times[1] - times[0]
    np.testing.assert_allclose((r["x"][0, 2:] - r["x"][0, :-2]) / (2 * dt), r["v"][0, 1:-1], rtol=0, atol=3e-3 * np.abs(r["v"]).max())


def test_long_calls_release_the_gil():
    # A Python thread counts while ssm_study runs on a built model (no Python callable inside): with
    # the GIL held for the call it could not run at all until the call returned.
    model = ssmkit.load_model(BEAM, {"mesh.elements": 3000})
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    thread = threading.Thread(target=count)
    start = time.monotonic()
    thread.start()
    ssmkit.ssm_study(model, orders=[5], validation={"frequencies": 0, "free_decay": False})
    end = time.monotonic()
    done.set()
    thread.join()
    during = [t for t in ticks if start < t < end]
    # Ticks every 5 ms through the call (at least a tenth of them under a loaded machine).
    assert len(during) > 0.1 * (end - start) / 0.005, (len(during), end - start)


def test_the_stub_names_what_the_package_exports():
    with open(os.path.join(os.path.dirname(ssmkit.__file__), "__init__.pyi")) as f:
        stub = ast.parse(f.read())
    names = {node.name for node in stub.body if isinstance(node, (ast.FunctionDef, ast.ClassDef))}
    assert set(ssmkit.__all__) - {"__version__"} <= names, set(ssmkit.__all__) - names
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            members = {m.name for m in node.body if isinstance(m, ast.FunctionDef)} - {"__init__"}
            missing = [m for m in members if not hasattr(getattr(ssmkit, node.name), m)]
            assert not missing, f"{node.name}: {missing} in the stub, not in the package"
        elif isinstance(node, ast.FunctionDef):
            assert callable(getattr(ssmkit, node.name))
            # The stub's arguments are the function's.
            assert [a.arg for a in node.args.args] == list(inspect.signature(getattr(ssmkit, node.name)).parameters), node.name
