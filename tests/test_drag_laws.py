"""The plugin's drag family (liggghts_plugin/src/drag_*.cpp, the code fix
pcdd/drag calls) at every state of coupling/vectors/drag.json equals the
reference kernels' forces to 1e-10 relative (zero slip: exactly zero), and
its Re^p cache the exact law."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.coupling.vectors import VECTORS_DIR
from liggfoam.models import drag


VECTORS = json.loads((VECTORS_DIR / "drag.json").read_text())


@pytest.mark.parametrize("choice", list(VECTORS["force"]))
def test_cpp_drag_laws_match_vectors(choice):
    vec = VECTORS
    correction = choice.split("/")[1]
    params = vec["parameters"].get(correction, {})
    token = choice + (":" + ",".join(f"{n}={v!r}" for n, v in params.items()) if params else "")
    # JSON floats are shortest round-trip reprs: passing them on as text is exact.
    rows = "".join(f"{token} {vec['d_p']!r} {vec['rho_g']!r} {vec['mu_g']!r} "
                   f"{u[0]!r} {u[1]!r} 0.0 {v[0]!r} {v[1]!r} 0.0 {e!r}\n"
                   for u, v, e in zip(vec["u"], vec["v"], vec["eps"]))
    exe = paths.ROOT / "build" / "tests" / "drag_law_check"
    assert exe.is_file(), "run 'make build'"
    out = subprocess.run([str(exe)], input=rows,
                         capture_output=True, text=True, check=True).stdout
    force = np.array([line.split() for line in out.splitlines()], dtype=float)
    want = np.array(vec["force"][choice])
    np.testing.assert_allclose(force[:, :2], want, rtol=1e-10, atol=0)
    assert np.all(force[:, 2] == 0.0)
    assert np.all(force[0, :3] == 0.0), "zero slip gives zero force"


@pytest.mark.parametrize("model", ["pcdd", "pcdd-wenyu"])
def test_reynolds_power_cache_matches_the_exact_law(model):
    """fix pcdd/drag reaches Re^p from a per-particle cache (binomial series
    within 0.5 % of the last exact evaluation): along a slip that changes by
    0.01-0.3 % per step, as a particle's does between DEM steps, over a
    decade of Re and through reversals, every force equals the exact law's
    (pow every call) to 1e-12 relative, the series' stated bound with room
    for round-off; and many steps are served by the series, not by pow."""
    rng = np.random.default_rng(3)
    speed = [0.05]
    for _ in range(3000):
        speed.append(speed[-1] * (1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(1e-4, 3e-3)))
    speed = np.array(speed) * np.linspace(1.0, 10.0, len(speed))
    angle = np.linspace(0.0, 0.3, len(speed))
    rows = "".join(f"{model} 5.4e-05 1.28 1.7e-05 {float(s * np.sin(a))!r} {float(s * np.cos(a))!r} 0.0 0.0 0.0 0.0 0.87\n"
                   for s, a in zip(speed, angle))
    exe = paths.ROOT / "build" / "tests" / "drag_law_check"
    exact, cached = (np.array([l.split() for l in subprocess.run(
        [str(exe), *flag], input=rows, capture_output=True, text=True, check=True).stdout.splitlines()],
        dtype=float) for flag in ([], ["--cache"]))
    np.testing.assert_allclose(cached[:, :2], exact[:, :2], rtol=1e-12, atol=0)
    assert np.mean(cached[:, 1] != exact[:, 1]) > 0.25, "the series should serve many steps (its round-off differs)"


@pytest.mark.parametrize("law", list(drag.LAWS))
def test_batch_loop_gives_the_particle_loops_bits(law):
    """fix pcdd/drag evaluates a step's particles as one batch through the
    law's batch loop (DragLaw::forces: vectorised where the law has one);
    37 particles over 120 steps, each with its own Re^p cache, slips that
    drift by 0.01-0.3 % a step (the series serves), jump by 5-20 % now and
    then (pow renews the cache), reverse, and one at rest: every force
    equals the particle-by-particle path's to the last bit."""
    rng = np.random.default_rng(11)
    particles, steps = 37, 120
    speed = rng.uniform(0.02, 3.0, particles)
    angle = rng.uniform(0.0, 2.0 * np.pi, particles)
    rows = []
    for _ in range(steps):
        speed = speed * (1.0 + rng.choice([-1.0, 1.0], particles) * rng.uniform(1e-4, 3e-3, particles))
        jump = rng.random(particles) < 0.03
        speed = np.where(jump, speed * rng.uniform(1.05, 1.2, particles), speed)
        speed[0] = 0.0
        angle = np.where(rng.random(particles) < 0.01, angle + np.pi, angle)
        eps = 0.5 + 0.45 * np.abs(np.sin(angle))
        rows += [f"{law} 5.4e-05 1.28 1.7e-05 {float(s * np.cos(a))!r} {float(s * np.sin(a))!r} 0.0 0.0 0.0 0.0 "
                 f"{float(e)!r}\n" for s, a, e in zip(speed, angle, eps)]
    text = "".join(rows)
    exe = paths.ROOT / "build" / "tests" / "drag_law_check"
    run = lambda *flags: subprocess.run([str(exe), *flags], input=text, capture_output=True, text=True,
                                        check=True).stdout.splitlines()
    one_by_one, batched, exact = run("--cache", "--particles", str(particles)), run("--batch", str(particles)), run()
    assert len(batched) == len(one_by_one) == particles * steps
    differing = [k for k, (a, b) in enumerate(zip(one_by_one, batched)) if a != b]
    assert not differing, f"{len(differing)} forces differ, first at line {differing[0]}: " \
                          f"{one_by_one[differing[0]]} vs {batched[differing[0]]}"
    if law in ("study", "wen-yu", "wen-yu-total", "gidaspow"):  # the laws with a Re^p
        served = np.mean([a != b for a, b in zip(one_by_one, exact)])
        assert 0.2 < served < 0.95, f"both the cache's series and pow should serve ({served:.2f} by the series)"
