"""Repeated calls do not leak: the Python callables the C++ side holds are released (reference
counts back where they were, on success and on error), the C++ owners of numpy views die with
their last view, and the heap in use stays flat over repeated model loads and studies."""
import ctypes
import gc
import sys
import weakref

import numpy as np
import pytest
import scipy.sparse as sp

import ssmkit
from reference import BEAM


class _Mallinfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t)
                for name in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]


_libc = ctypes.CDLL(None)
_libc.mallinfo2.restype = _Mallinfo2


def heap_in_use_mb():
    """The bytes malloc has handed out and not had back (glibc's mallinfo2 over every arena: chunks
    in use plus mmapped blocks): unlike the RSS, independent of whether freed memory went back to
    the system (the RSS after freeing a model swings by tens of MB with glibc's mmap threshold)."""
    m = _libc.mallinfo2()
    return (m.uordblks + m.hblkhd) / 2**20


def chain(n=12, k3=0.3):
    """A chain of unit masses and springs, a cubic spring to ground at its free end (f, df/dx)."""
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="lil")
    K[n - 1, n - 1] = 1.0
    M = sp.identity(n, format="csc")

    def force(x):
        f = np.zeros_like(x)
        f[-1] = k3 * x[-1] ** 3
        return f

    def tangent(x):
        return sp.csc_matrix(([3 * k3 * x[-1] ** 2], ([n - 1], [n - 1])), shape=(n, n))

    loads = np.zeros((n, 1))
    loads[-1, 0] = 1.0
    outputs = sp.csr_matrix(([1.0], ([0], [n - 1])), shape=(1, n))
    return sp.csc_matrix(K), M, force, tangent, loads, outputs


def test_callables_held_by_the_cpp_side_are_released():
    K, M, force, tangent, loads, outputs = chain()
    n = K.shape[0]

    def forcing(t):
        return 0.01 * loads[:, 0] * np.cos(0.2 * t)

    held = (force, tangent, forcing)
    before = [sys.getrefcount(f) for f in held]
    force_references = sys.getrefcount(force)
    for _ in range(3):
        system = ssmkit.System(M, K, rayleigh=(0.0, 0.05), force=force, tangent=tangent, loads=loads, outputs=outputs,
                               output_names=["x_end"], amplitude_scale=0.1)
        assert sys.getrefcount(force) == force_references + 1  # the system holds the force ...
        # By periods: the references are what is counted here, not the orbit's convergence (shooting
        # integrates the orbit once per GMRES iteration, each call of f a Python call).
        study = ssmkit.ssm_study(system, orders=[3, 5], forcing={"eps": 1e-3, "omega_range": (0.8, 1.2)},
                                 validation={"frequencies": 1, "periods": 4, "method": "periods"})
        W = study.W
        run = ssmkit.integrate(system, np.zeros(n), np.zeros(n), np.linspace(0, 10, 11), forcing=forcing)
        control = ssmkit.control_study(system, actuator=0, feedback_displacements=[0], feedback_velocities=[0], tracked=0,
                                       ssm_order=3, parametric_order=2, reference={"amplitudes": [0.05]}, check={"periods": 3, "measure_periods": 1})
        series = control.cases[0]["ssm"]["full_model"]["observed"]
        del system, study, W, run, control, series
    gc.collect()
    assert [sys.getrefcount(f) for f in held] == before  # ... and lets go of it with its last owner


def test_callables_are_released_when_a_call_fails():
    K, M, force, tangent, loads, outputs = chain()

    def broken_force(x):
        if np.abs(x).max() > 0:
            raise ValueError("diverged")
        return np.zeros_like(x)

    def broken_forcing(t):
        raise ValueError("no load at t")

    def wrong_tangent(x):
        return 2 * tangent(x) + sp.identity(len(x))

    held = (broken_force, broken_forcing, wrong_tangent)
    before = [sys.getrefcount(f) for f in held]
    system = ssmkit.System(M, K, force=force, loads=loads, outputs=outputs, amplitude_scale=0.1)
    for _ in range(3):
        with pytest.raises(ssmkit.Error):
            ssmkit.System(M, K, force=broken_force)
        with pytest.raises(ssmkit.Error):
            ssmkit.System(M, K, force=force, tangent=wrong_tangent)
        with pytest.raises(ssmkit.Error):
            ssmkit.integrate(system, np.zeros(K.shape[0]), np.zeros(K.shape[0]), [0.0, 1.0], forcing=broken_forcing)
    gc.collect()
    assert [sys.getrefcount(f) for f in held] == before


def test_the_owner_of_views_lives_exactly_as_long_as_its_views():
    model = ssmkit.load_model(BEAM, {"mesh.elements": 20})
    study = ssmkit.ssm_study(model, orders=[3], validation={"frequencies": 0, "free_decay": False})
    owner = weakref.ref(study._run)
    views = [study.W, study.V, study.R, study.spectrum["shapes"]]
    del study
    gc.collect()
    assert owner() is not None  # the views hold it
    del views
    gc.collect()
    assert owner() is None  # and nothing else does
    modes = model.modes(3)
    spectrum = weakref.ref(modes["shapes"].base)
    shapes = modes["shapes"]
    del modes
    gc.collect()
    assert spectrum() is not None
    del shapes
    gc.collect()
    assert spectrum() is None


def test_repeated_models_are_freed():
    overrides = {"mesh.elements": 20000}  # 60,000 DOF: K, M, C and the force hold ~ 20 MB
    model = ssmkit.load_model(BEAM, overrides)
    size = sum(a.data.nbytes + a.indices.nbytes for a in (model.K, model.M, model.C)) / 2**20
    del model
    gc.collect()
    before = heap_in_use_mb()
    for _ in range(8):
        m = ssmkit.load_model(BEAM, overrides)
        _ = m.K
        del m, _
    gc.collect()
    growth = heap_in_use_mb() - before
    # One leaked model would hold >= size; what stays is caches of a few kB (measured 0).
    assert growth < 0.05 * size, f"the heap grew {growth:.3f} MB over 8 loads of a {size:.1f} MB model"


def test_repeated_studies_do_not_grow_the_process():
    # A 2,000-element beam (6,000 DOF) to O(5): one study's SSM coefficients and modes alone hold
    # `size` ~ 6 MB (its builder's factorisations more). The first run is not counted (the
    # libraries' one-time set-up); what stays afterwards is caches of a few kB (measured 9 kB).
    model = ssmkit.load_model(BEAM, {"mesh.elements": 2000})
    arguments = dict(model.ssm_arguments, orders=[3, 5], forcing=None, validation={"frequencies": 0, "free_decay": False})
    study = ssmkit.ssm_study(model, **arguments)
    size = (study.W.nbytes + study.V.nbytes + study.spectrum["vectors"].nbytes + study.spectrum["shapes"].nbytes) / 2**20
    del study
    gc.collect()
    before = heap_in_use_mb()
    for _ in range(6):
        study = ssmkit.ssm_study(model, **arguments)
        tables = (study.backbone, study.reduced_dynamics, study.W, study.spectrum)
        del study, tables
    gc.collect()
    growth = heap_in_use_mb() - before
    assert growth < 0.05 * size, f"the heap grew {growth:.3f} MB over 6 studies of {size:.1f} MB of coefficients and modes each"
