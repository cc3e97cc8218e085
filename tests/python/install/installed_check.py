"""Run by run_install_test.cmake: the package installed under SSMKIT_INSTALL_PREFIX imports, loads
the installed libraries (not the build tree's) and runs a small study.

    installed_check.py CONFIG OUT
"""
import os
import sys

import numpy as np

prefix = os.path.realpath(os.environ["SSMKIT_INSTALL_PREFIX"])
config, out = sys.argv[1], sys.argv[2]

import ssmkit  # noqa: E402
from ssmkit import _ssmkit  # noqa: E402

for module in (ssmkit, _ssmkit):
    assert os.path.realpath(module.__file__).startswith(prefix + os.sep), f"{module.__name__} from {module.__file__}, not {prefix}"
with open("/proc/self/maps") as f:
    libraries = {line.split()[-1] for line in f if "libssmkit_" in line}
assert libraries, "no libssmkit_*.so mapped"
outside = [path for path in libraries if not os.path.realpath(path).startswith(prefix + os.sep)]
assert not outside, f"libraries from outside the prefix: {outside}"

# A small study from the installed config (40 elements, O(3)): the backbone of the first mode
# starts at its linear frequency (the backbone's first point is the smallest amplitude).
model = ssmkit.load_model(config, overrides={"mesh.elements": 40})
study = ssmkit.ssm_study(model, orders=[3], validation={"frequencies": 0, "free_decay": False})
w1 = model.modes(1)["frequencies_rad_s"][0]
backbone = study.results["backbone"]
assert len(backbone) > 2
assert abs(backbone[0]["frequency_rad_s"] - w1) < 1e-3 * w1, (backbone[0], w1)
results = ssmkit.run_ssm(config, overrides={"mesh.elements": 40, "ssm.orders": [3], "ssm.forcing": None,
                                            "ssm.validation.frequencies": 0, "ssm.validation.free_decay": False}, out=out)
assert results["complete"] is True
np.testing.assert_allclose(results["normal_form_gamma"][0]["re"], study.results["normal_form_gamma"][0]["re"], rtol=1e-9)
print(f"installed ssmkit {ssmkit.__version__} from {os.path.dirname(ssmkit.__file__)}: {len(libraries)} libraries from the prefix")
