"""The nonlinear force as a black box from Python: a Python callable f(x) (and optionally its tangent)
instead of the built force gives the built model's SSM, backbone and full-model runs."""
import os

import numpy as np
import pytest
import scipy.sparse as sp

import ssmkit
from reference import BEAM, OUTPUT, PLATE, chain_force, chain_tensors, write_chain

PLUGIN = os.environ["SSMKIT_TEST_FORCE_PLUGIN"]

BEAM_RAYLEIGH = (0.0, 1.4285714285714286e-4)  # the beam config's damping: {alpha: 0, beta: 1.4285714285714286e-4}
NO_CHECK = {"frequencies": 0, "free_decay": False}


def twin(model, rayleigh, amplitude_scale, **kw):
    """The model as a System whose force is the built one called from Python."""
    return ssmkit.System(model.M, model.K, rayleigh=rayleigh, force=model.force, loads=model.loads, load_names=model.load_names,
                         outputs=model.outputs, output_names=model.output_names, amplitude_scale=amplitude_scale, **kw)


def gammas(study):
    return np.array([complex(g["re"], g["im"]) for g in study.results["normal_form_gamma"]])


def test_a_system_from_arrays_with_a_python_force_gives_the_built_models_ssm():
    model = ssmkit.load_model(BEAM)
    # The config's Rayleigh damping (damping: {alpha: 0, beta: 1.4285714285714286e-4}).
    system = twin(model, BEAM_RAYLEIGH, 1e-3)
    forcing = {"load": 0, "eps": 5e-4, "omega_range": (0.9, 1.1)}
    built = ssmkit.ssm_study(model, orders=[3, 5], forcing=forcing, validation=NO_CHECK)
    calls = system.force_calls
    blind = ssmkit.ssm_study(system, orders=[3, 5], forcing=forcing, validation=NO_CHECK)
    assert system.force_calls > calls
    # The calls per order (every one of the SSM's orders past the linear one makes some) and those of
    # the O(eps) part are parts of the study's calls; the built force counts none.
    per_order = [o["force_calls"] for o in blind.results["timings"]["per_order"]]
    assert all(c > 0 for c in per_order[1:]), per_order
    forced = blind.results["forced_part"]["force_calls"]
    assert forced >= 0 and sum(per_order) + forced <= system.force_calls - calls
    assert all(o["force_calls"] is None for o in built.results["timings"]["per_order"])
    # The same K, M, C and force, the force only through its evaluations (exact polarisation of a
    # cubic), but the assembled K where the built model solves in strain form: the solves may differ
    # by eps cond(K) (~1e-9 for this 10-element strip); measured 2e-13 and 1.7e-12 on gamma_1, gamma_2.
    np.testing.assert_allclose(gammas(blind), gammas(built), rtol=1e-9)
    # W(p) at a point of the backbone: real for conjugate p, the same displacement.
    p = np.array([1e-3 * np.exp(0.4j), 1e-3 * np.exp(-0.4j)])
    w_built, w_blind = built.displacement_at(p), blind.displacement_at(p)
    assert np.abs(w_built.imag).max() <= 1e-12 * np.abs(w_built).max()
    np.testing.assert_allclose(w_blind.real, w_built.real, atol=1e-9 * np.abs(w_built).max())
    assert built.results["frc"] and blind.results["frc"]


def test_the_plates_force_as_a_python_callable_gives_the_built_backbone_and_gammas():
    # SSMTool's plate with the config's study (O(3, 5, 7), its forcing): the black box's forms are
    # exact for the cubic von Karman force (polarisation), so the two paths differ by the solves'
    # rounding; the bound is 1e-8 relative (measured 1e-14 on gamma, 2e-12 on W).
    model = ssmkit.load_model(PLATE)
    arguments = dict(model.ssm_arguments, validation=NO_CHECK)
    built = ssmkit.ssm_study(model, **arguments)
    system = twin(model, (1.0, 4.0e-6), 0.01)  # the config's damping {alpha: 1, beta: 4e-6}, thickness 10 mm
    blind = ssmkit.ssm_study(system, **arguments)
    np.testing.assert_allclose(blind.gamma, built.gamma, rtol=1e-8)
    for key in ("amplitude", "frequency_rad_s", "damping", "rho"):
        np.testing.assert_allclose(blind.backbone[key], built.backbone[key], rtol=1e-8, atol=1e-8 * np.abs(built.backbone[key]).max())
    np.testing.assert_allclose(blind.W, built.W, rtol=0, atol=1e-8 * np.abs(built.W).max())
    assert system.force_calls > 0


def test_a_python_tangent_is_used_by_the_full_model_and_agrees_with_the_difference_tangent():
    model = ssmkit.load_model(BEAM)
    by_difference = twin(model, BEAM_RAYLEIGH, 1e-3)
    by_tangent = twin(model, BEAM_RAYLEIGH, 1e-3, tangent=model.tangent)
    x = 1e-3 * np.random.default_rng(7).standard_normal(model.dof)
    exact = model.tangent(x)
    # The difference tangent (central differences over K's pattern, h = eps^(1/3) max|x|): its
    # error is h^2 |D3 f| / 6 + eps |f| / h ~ 1e-10 of |df/dx|; the given tangent is passed through.
    D = by_difference.tangent(x)
    assert abs(D - exact).max() <= 1e-8 * abs(exact).max()
    assert abs(by_tangent.tangent(x) - exact).max() == 0
    # A forced run of the full model with each: the same trajectory to the integrator's tolerance
    # (the Newton matrix changes the iterations, not the solution: rtol 1e-8 of the amplitude, and
    # 1e-6 leaves room for the two runs' different step sequences), the given tangent called
    # instead of 2 x groups force calls per Jacobian.
    times = np.linspace(0.0, 2.0, 41)
    load = model.loads[:, 0]

    def forcing(t):
        return 0.05 * load * np.cos(5.2 * t)  # near the first resonance, 5.17 rad/s

    runs = {}
    for name, system in (("difference", by_difference), ("tangent", by_tangent)):
        calls, tangents = system.force_calls, system.tangent_calls
        r = ssmkit.integrate(system, np.zeros(model.dof), np.zeros(model.dof), times, forcing=forcing, rtol=1e-8, atol=1e-14)
        assert r["success"], r["message"]
        runs[name] = (r["x"], system.force_calls - calls, system.tangent_calls - tangents)
    (x_difference, calls_difference, _), (x_tangent, calls_tangent, tangent_calls) = runs["difference"], runs["tangent"]
    scale = np.abs(x_difference).max()
    assert scale > 1e-3  # a nonlinear amplitude (the beam is 1 mm thick)
    np.testing.assert_allclose(x_tangent, x_difference, rtol=0, atol=1e-6 * scale)
    assert tangent_calls > 0 and calls_tangent < calls_difference
    # The same against the built model's own full model (its analytic tangent, strain form).
    built = ssmkit.integrate(model, np.zeros(model.dof), np.zeros(model.dof), times, forcing=forcing, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(x_tangent, built["x"], rtol=0, atol=1e-6 * scale)


def chain_system(n, **force):
    """The chain of tests/plugins/chain_force.c (unit masses and springs, the first grounded), loads
    and outputs by DOF, with the given force."""
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="lil")
    K[n - 1, n - 1] = 1.0
    return ssmkit.System(sp.identity(n, format="csc"), sp.csc_matrix(K), rayleigh=(0.0, 0.02), loads={"tip": n - 1},
                         outputs={"tip_x": n - 1}, amplitude_scale=0.1, **force)


def test_tensors_from_coo_arrays_give_the_force_its_callable_and_its_plugin_give():
    n = 10
    quadratic, cubic = chain_tensors(n)
    tensors = chain_system(n, quadratic=tuple(quadratic.T), cubic=cubic)  # a tuple of columns, or rows
    callable_ = chain_system(n, force=chain_force)
    plugin = ssmkit.load_model(write_chain(os.path.join(OUTPUT, "python-tensor-chain"), n, f"{{plugin: {PLUGIN}, symbol: chain_force}}"))
    assert tensors.load_names == ["tip"] and tensors.output_names == ["tip_x"]
    x = np.linspace(-0.1, 0.2, n)
    f = chain_force(x)
    np.testing.assert_allclose(tensors.force(x), f, rtol=0, atol=1e-14 * np.abs(f).max())
    # The tensors' tangent is exact; the black box's differences over K's pattern agree to ~1e-10.
    exact = tensors.tangent(x)
    assert abs(callable_.tangent(x) - exact).max() <= 1e-8 * abs(exact).max()
    no_check = {"frequencies": 0, "free_decay": False}
    gammas = [ssmkit.ssm_study(s, orders=[3, 5], validation=no_check).gamma for s in (tensors, callable_, plugin)]
    # The tensor path composes f2, f3 directly, the other two polarise evaluations (exact for a
    # cubic): the same normal form to the solves' rounding.
    np.testing.assert_allclose(gammas[1], gammas[0], rtol=1e-10)
    np.testing.assert_allclose(gammas[2], gammas[0], rtol=1e-10)
    assert callable_.force_calls > 0 and tensors.force_calls == 0


def test_bad_tensors_name_the_entry():
    quadratic, cubic = chain_tensors(4)
    with pytest.raises(ssmkit.Error, match=rf"TensorForce.quadratic\[{len(quadratic)}\] index = 4: need an index in \[0, 4\)"):
        chain_system(4, quadratic=np.vstack([quadratic, [[0, 4, 0, 1.0]]]))
    with pytest.raises(ssmkit.Error, match=rf"TensorForce.cubic\[{len(cubic)}\].value = nan: need a finite value"):
        chain_system(4, cubic=np.vstack([cubic, [[0, 1, 2, 3, np.nan]]]))
    with pytest.raises(ssmkit.Error, match=r"System: cubic = an array of shape \(\d+, 4\)"):
        chain_system(4, cubic=quadratic)
    with pytest.raises(ssmkit.Error, match="both a force and tensors"):
        chain_system(4, force=chain_force, quadratic=quadratic)
    with pytest.raises(ssmkit.Error, match=r"outputs\['tip'\] = 7: a DOF index 0..3"):
        ssmkit.System(sp.identity(4, format="csc"), sp.identity(4, format="csc"), outputs={"tip": 7})
