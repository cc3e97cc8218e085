"""The Python results against the command-line tool's results.json on the shipped configs: the job
(ssmkit.run_ssm) and the library calls (ssmkit.ssm_study on the config's model) with every table as
numpy, and the views of the study's memory (no copy, the owner kept alive).

Tolerance: 1e-9 of each list's scale (reference.compare): two processes differ by rounding only.
"""
import gc
import os
import sys

import numpy as np
import pytest

import ssmkit
from reference import BEAM, OUTPUT, PLATE, PLATE_1TO1, complex_list, compare, rows, run_cli

# The keys only the job writes (its files, the config it read) or that measure the run.
JOB_ONLY = {"config", "overrides", "element", "complete", "ssm_deformation"}

# Each config as shipped, with its full-model checks cut to what keeps the test in seconds: the
# beam keeps one forced steady state and its free decay (4 periods), the plates none (the beam
# already covers the checks' tables; the plate's would take 15 s).
CASES = {
    "beam": (BEAM, ["ssm.validation.frequencies=1", "ssm.validation.periods=4"]),
    "plate": (PLATE, ["ssm.validation.frequencies=0", "ssm.validation.free_decay=false"]),
    "plate_1to1": (PLATE_1TO1, ["ssm.validation.frequencies=0"]),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    """The CLI's results.json, run_ssm's dict and the study of ssm_study on the same config."""
    name = request.param
    config, sets = CASES[name]
    cli = run_cli("ssm", config, os.path.join(OUTPUT, f"python-tables-cli-{name}"), sets)
    job = ssmkit.run_ssm(config, overrides=sets, out=os.path.join(OUTPUT, f"python-tables-py-{name}"))
    model = ssmkit.load_model(config, overrides=sets)
    study = ssmkit.ssm_study(model, **model.ssm_arguments)
    return name, cli, job, study


def test_run_ssm_is_the_command_line_tools_job(case):
    _, cli, job, _ = case
    assert job["complete"] is True
    compare(cli, job)


def test_ssm_study_results_are_the_tools_results(case):
    _, cli, _, study = case
    compare({k: v for k, v in cli.items() if k not in JOB_ONLY}, study.results)


def test_tables_hold_the_tools_values(case):
    name, cli, _, study = case
    orders = cli["orders"]
    for o in orders:
        if study.multimode:
            backbone_keys = ["frequency_rad_s", "amplitude", "branch", "family", "amplitudes", "master_amplitudes"]
            frc_keys = ["omega_rad_s", "amplitude", "stable", "branch", "amplitudes", "master_amplitudes", "modal_amplitudes"]
        else:
            backbone_keys = ["amplitude", "frequency_rad_s", "damping", "rho"]
            frc_keys = ["omega_rad_s", "amplitude", "stable", "branch", "rho", "trusted"]
        compare(cli["backbone_by_order"][str(o)], rows(study.backbone, backbone_keys, o), f"{name}.backbone[{o}]")
        expected = cli["frc_by_order"][str(o)]
        got = rows(study.frc, frc_keys, o)
        if "harmonics" in study.frc:
            # The output harmonics (continuation paths): results.json's {re, im} per output row and their moduli.
            for g, h in zip(got, study.frc["harmonics"][np.asarray(study.frc["order"]) == o]):
                if not np.isnan(h).all():
                    g["harmonics"] = [[{"re": c.real, "im": c.imag} for c in row] for row in h.tolist()]
                    g["harmonic_amplitudes"] = np.abs(h).tolist()
        compare(expected, got, f"{name}.frc[{o}]")
    assert len(study.frc["omega_rad_s"]) > 100  # every order's whole response, not a sample
    if study.multimode:
        assert study.output_names == cli["frc_outputs"]
        assert study.frc["amplitudes"].shape == (len(study.frc["order"]), len(cli["frc_outputs"]))
        bif = study.bifurcations
        assert bif["type"], "the 1:1 plate's response has folds"
        expected = [{k: v for k, v in b.items()} for b in cli["bifurcations"]]
        got = rows(bif, ["type", "omega_rad_s", "amplitude", "order", "branch"])
        for g, b, h in zip(got, expected, bif["frequency_rad_s"]):
            if "frequency_rad_s" in b:
                g["frequency_rad_s"] = float(h)
        compare(expected, got, f"{name}.bifurcations")
    else:
        compare(cli["invariance_residual"], rows(study.invariance_residual, ["order", "rho", "amplitude", "relative_residual"]),
                f"{name}.invariance_residual")
        g = complex_list(cli["normal_form_gamma"])
        np.testing.assert_allclose(study.gamma, g, rtol=1e-9)
    compare([{"row": m["row"], "exponents": m["exponents"], "re": m["coefficient"]["re"], "im": m["coefficient"]["im"]}
             for m in cli["reduced_dynamics"]],
            [{"row": r, "exponents": e.tolist(), "re": c.real, "im": c.imag}
             for r, e, c in zip(study.reduced_dynamics["row"].tolist(), study.reduced_dynamics["exponents"],
                                study.reduced_dynamics["coefficient"].tolist())], f"{name}.reduced_dynamics")
    Y = complex_list(cli["output_coefficients"])
    np.testing.assert_allclose(study.output_coefficients, Y, rtol=0, atol=1e-9 * np.abs(Y).max())
    np.testing.assert_allclose(study.spectrum["eigenvalues"], complex_list(cli["eigenvalues"]), rtol=1e-9)
    np.testing.assert_allclose(study.spectrum["natural_frequencies_rad_s"], cli["natural_frequencies_rad_s"], rtol=1e-9)
    forced = cli["validation"]["forced_steady_states"]
    table = study.validation["forced_steady_states"]
    if forced and not study.multimode:
        keys = ["omega_rad_s", "amplitude_rom", "amplitude_full", "relative_error", "rho", "inside_trusted_domain", "periods",
                "integrator_success", "shooting", "periodicity_defect", "newton_steps"]
        compare([{k: f[k] for k in keys} for f in forced], rows(table, keys), f"{name}.validation")
    else:
        assert len(table["omega_rad_s"]) == len(forced)
    decay = cli["validation"].get("free_decay")
    if decay:
        d = study.validation["free_decay"]
        np.testing.assert_allclose(d["relative_rms_error"], decay["relative_rms_error"], rtol=1e-6)
        # The table's series are the check's own: its relative RMS difference follows from them.
        rms = np.sqrt(np.mean((d["full"] - d["rom"]) ** 2) / np.mean(d["full"] ** 2))
        np.testing.assert_allclose(rms, d["relative_rms_error"], rtol=1e-6)


def test_the_ssm_coefficients_reproduce_w_and_r_at_a_point(case):
    # W(p) = sum_m w_m p^m and R(p) = sum_m R_m p^m over the exponents: the views are the expansion
    # the study evaluates (to rounding of the sums, 1e-12 of the largest term).
    _, _, _, study = case
    d = study.dimension
    rng = np.random.default_rng(5)
    q = 1e-3 * (rng.standard_normal(d // 2) + 1j * rng.standard_normal(d // 2))
    p = np.empty(d, dtype=complex)
    p[0::2], p[1::2] = q, q.conj()
    monomials = np.prod(p[None, :] ** study.exponents, axis=1)
    w = study.W @ monomials
    np.testing.assert_allclose(w, study.displacement_at(p), rtol=0, atol=1e-12 * np.abs(study.W).sum(axis=1).max())
    np.testing.assert_allclose(study.R @ monomials, study.reduced_at(p), rtol=0, atol=1e-12 * np.abs(study.R).max())
    np.testing.assert_allclose(study.V @ monomials, study.velocity_at(p), rtol=0, atol=1e-12 * np.abs(study.V).sum(axis=1).max())
    # The first-order coefficients are the master eigenvectors (w_{e_j} = phi_j).
    first = [int(np.flatnonzero((study.exponents == np.eye(d, dtype=int)[j]).all(axis=1))[0]) for j in range(d)]
    np.testing.assert_allclose(study.W[:, first], study.master_vectors, rtol=0, atol=1e-14 * np.abs(study.master_vectors).max())


def test_large_arrays_are_views_of_the_studys_memory_and_keep_it_alive():
    model = ssmkit.load_model(BEAM)
    study = ssmkit.ssm_study(model, orders=[3, 5], validation={"frequencies": 0, "free_decay": False})
    run = study._run
    W1, W2 = study.W, study.W
    # Two accesses are two arrays over the same memory: a view, not a copy, and read-only.
    assert W1 is not W2 and np.shares_memory(W1, W2)
    assert not W1.flags["OWNDATA"] and not W1.flags["WRITEABLE"]
    assert W1.base is run
    shapes = study.spectrum["shapes"]
    assert np.shares_memory(shapes, study.spectrum["shapes"]) and shapes.base is run
    assert np.shares_memory(study.V, study.V) and np.shares_memory(study.R, study.R)
    with pytest.raises(ValueError):
        W1[0, 0] = 1.0
    # The arrays hold the study: dropping every other reference leaves it alive, the data intact.
    w_before = W1.copy()
    p = np.array([1e-3 * np.exp(0.3j), 1e-3 * np.exp(-0.3j)])
    x_before = study.displacement_at(p)
    references = sys.getrefcount(run)
    extra = [study.W for _ in range(5)]
    assert sys.getrefcount(run) == references + 5  # each view holds one reference to its owner
    del extra
    assert sys.getrefcount(run) == references
    del study, run, model, W2, shapes
    gc.collect()
    np.testing.assert_array_equal(W1, w_before)
    monomials = np.prod(p[None, :] ** W1.base.exponents, axis=1)
    np.testing.assert_allclose(W1 @ monomials, x_before, rtol=0, atol=1e-15)


def test_modes_are_views_of_their_spectrum():
    model = ssmkit.load_model(BEAM)
    modes = model.modes(4)
    shapes = modes["shapes"]
    assert not shapes.flags["OWNDATA"] and not shapes.flags["WRITEABLE"]
    assert shapes.base is modes["frequencies_rad_s"].base  # one spectrum owns them all
    M = model.M
    np.testing.assert_allclose(shapes.T @ (M @ shapes), np.eye(4), atol=1e-10)
    del modes, model
    gc.collect()
    np.testing.assert_allclose(shapes.T @ (M @ shapes), np.eye(4), atol=1e-10)  # still the spectrum's data
