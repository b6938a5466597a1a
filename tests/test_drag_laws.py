"""The plugin's drag laws (liggghts_plugin/src/drag_models.cpp, the code fix
pcdd/drag calls) at every state of coupling/vectors/drag.json equal the
reference kernels' forces to 1e-10 relative (zero slip: exactly zero)."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from liggfoam import paths
from liggfoam.vectors import VECTORS_DIR


@pytest.mark.parametrize("model", ["pcdd", "pcdd-wenyu", "wenyu-cell"])
def test_cpp_drag_laws_match_vectors(model):
    vec = json.loads((VECTORS_DIR / "drag.json").read_text())
    # JSON floats are shortest round-trip reprs: passing them on as text is exact.
    rows = "".join(f"{model} {vec['d_p']!r} {vec['rho_g']!r} {vec['mu_g']!r} "
                   f"{u[0]!r} {u[1]!r} 0.0 {v[0]!r} {v[1]!r} 0.0 {e!r}\n"
                   for u, v, e in zip(vec["u"], vec["v"], vec["eps"]))
    exe = paths.ROOT / "build" / "tests" / "drag_law_check"
    assert exe.is_file(), "run 'make build'"
    out = subprocess.run([str(exe)], input=rows,
                         capture_output=True, text=True, check=True).stdout
    force = np.array([line.split() for line in out.splitlines()], dtype=float)
    want = np.array(vec["force"][model])
    np.testing.assert_allclose(force[:, :2], want, rtol=1e-10, atol=0)
    assert np.all(force[:, 2] == 0.0)
    assert np.all(force[0] == 0.0), "zero slip gives zero force"
