"""A model that exists only in Python: a chain of n masses with linear springs and cubic (Duffing)
springs to ground, built with numpy/scipy, its nonlinear force a Python function. ssmkit reduces it
to the 2-D SSM of its first mode (using nothing but evaluations of the force), draws the backbone
and the forced response and checks them on the full model.

    PYTHONPATH=build/python python3 examples/python/duffing_chain.py [out-folder]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402

import ssmkit  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "out/python-duffing-chain"
os.makedirs(out, exist_ok=True)

n, k, kappa = 20, 1.0, 0.5  # masses, spring stiffness, cubic stiffness of each mass's ground spring
M = sp.identity(n, format="csc")
K = sp.diags([2 * k * np.ones(n), -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csc")  # fixed-fixed chain


def force(x):
    """The nonlinear part of the internal force: kappa x_i^3 on every mass."""
    return kappa * x**3


def tangent(x):
    """Its derivative df/dx = diag(3 kappa x_i^2), for the full-model runs (optional: without it they
    difference the force over K's pattern)."""
    return sp.diags(3 * kappa * x**2, format="csc")


tip = np.zeros((n, 1))
tip[n // 2, 0] = 1.0  # a load on the middle mass
H = sp.csr_matrix(([1.0], ([0], [n // 2])), shape=(1, n))  # output: the middle mass
system = ssmkit.System(M, K, rayleigh=(0.0, 0.2), force=force, tangent=tangent, loads=tip, load_names=["middle"], outputs=H,
                       output_names=["x_middle"], amplitude_scale=0.1)
study = ssmkit.ssm_study(system, orders=[3, 5, 7], forcing={"load": 0, "eps": 2e-4, "omega_range": (0.9, 1.1)},
                         validation={"frequencies": 3, "periods": 40, "free_decay": True})
r = study.results
print(f"{system.dof} DOF, first frequency {study.spectrum['natural_frequencies_rad_s'][0]:.6f} rad/s, "
      f"{system.force_calls} force calls, {system.tangent_calls} tangent calls")
checks = study.validation["forced_steady_states"]  # numpy columns
for omega, rom, full, error in zip(checks["omega_rad_s"], checks["amplitude_rom"], checks["amplitude_full"], checks["relative_error"]):
    print(f"  Omega {omega:.5f}: ROM {rom:.5g}, full model {full:.5g} ({100 * error:.3f} %)")

fig, (ax_b, ax_f) = plt.subplots(1, 2, figsize=(10, 4))
backbone, frc = study.backbone, study.frc  # every order's points, `order` a column
for order in r["orders"]:
    on = backbone["order"] == order
    ax_b.plot(backbone["frequency_rad_s"][on], backbone["amplitude"][on], label=f"O({order})")
    on = frc["order"] == order
    ax_f.plot(frc["omega_rad_s"][on], frc["amplitude"][on], ".", ms=2, label=f"O({order})")
ax_f.plot(checks["omega_rad_s"], checks["amplitude_full"], "kx", ms=8)
ax_b.set(xlabel="frequency (rad/s)", ylabel="amplitude", title="backbone of the Duffing chain")
ax_f.set(xlabel="forcing frequency (rad/s)", ylabel="amplitude", title="forced response (x: full model)")
ax_b.legend()
ax_f.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "duffing_chain.png"), dpi=120)
print("wrote", os.path.join(out, "duffing_chain.png"))
