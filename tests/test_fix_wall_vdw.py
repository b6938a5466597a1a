"""fix wall/vdw: one particle near each wall feels twice the pair value of
liggfoam.models.kernels.vdw_force (wall=True), towards the wall; walls not named
(the inlet plane y = 0 and the top, by default) exert nothing. Tolerance 1e-10 relative, plus the
round-off of a gap taken from positions near x = D: 2 * 2.2e-16 * D / s
relative in s, twice that in the force."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header

from liggghts_runs import dump_per_atom, dump_snapshots, run_liggghts

MAT = Material()
R = MAT.diameter / 2
D, L, HAMAKER = 2.5e-3, 4e-3, 1e-20


def _wall_script(x, y, fix_args: str) -> str:
    return (header(D, L, MAT)
            + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
            + "timestep        2.5e-7\n" + create_particles(x, y, MAT)
            + f"fix             vdw all wall/vdw {fix_args}\n"
            + "dump            d all custom 1 f.dump id fx fy\n"
            + 'dump_modify     d sort id format "%d %.17g %.17g"\n'
            + "run             0\n")


def _wall_forces(folder, x, y, fix_args: str, h0: float = k.H0) -> np.ndarray:
    """Forces (id, fx, fy) on particles at (x, y) under fix wall/vdw with fix_args and h0."""
    run_liggghts(folder, _wall_script(x, y, f"{fix_args} h0 {h0!r}"))
    return dump_per_atom(folder, "f.dump")


@pytest.mark.parametrize("gap", [0.5 * k.H0, k.H0, 10 * k.H0, 1e-7, 0.9 * R, 1.1 * R])
def test_wall_force_is_twice_the_pair_value(tmp_path, gap):
    # Near x = 0, near x = D, near y = 0, near y = L (by default only the
    # side walls attract: the inlet plane is no sticky wall, nor the top).
    x = np.array([R + gap, D - R - gap, 1.25e-3, 0.6e-3])
    y = np.array([1.0e-3, 2.0e-3, R + gap, L - R - gap])
    f = _wall_forces(tmp_path, x, y, repr(HAMAKER))
    want = float(k.vdw_force(gap, HAMAKER, MAT.diameter, wall=True, cutoff=R))
    far_wall_tol = 1e-10 + 4 * 2.2e-16 * D / max(gap, k.H0)
    assert f[0, 1] == pytest.approx(-want, rel=1e-10, abs=0)   # pulled to x = 0
    assert f[1, 1] == pytest.approx(want, rel=far_wall_tol, abs=0)  # pulled to x = D
    assert f[2, 2] == 0.0 and f[3, 2] == 0.0 and f[0, 2] == 0.0 and f[2, 1] == 0.0
    if gap < R:
        assert want == pytest.approx(2 * float(k.vdw_force(gap, HAMAKER, MAT.diameter)), rel=1e-14)


def test_the_inlet_plane_attracts_when_named(tmp_path):
    gap = 10 * k.H0
    f = _wall_forces(tmp_path, np.array([1.25e-3]), np.array([R + gap]), f"{HAMAKER!r} walls xlo xhi ylo")
    assert f[0, 2] == pytest.approx(-float(k.vdw_force(gap, HAMAKER, MAT.diameter, wall=True)), rel=1e-10)


def test_named_walls_only(tmp_path):
    gap = 10 * k.H0
    x, y = np.array([1.25e-3]), np.array([L - R - gap])
    f = _wall_forces(tmp_path, x, y, f"{HAMAKER!r} walls yhi")
    assert f[0, 2] == pytest.approx(float(k.vdw_force(gap, HAMAKER, MAT.diameter, wall=True)), rel=1e-10)


def test_h0_is_required_and_caps_the_force_at_its_value(tmp_path):
    # the material's H0 (a case key): no value of the fix's own
    x, y = np.array([R + 1e-9]), np.array([1.0e-3])
    text = run_liggghts(tmp_path, _wall_script(x, y, f"{HAMAKER!r} walls xlo"), name="no_h0", expect_failure=True)
    assert "fix wall/vdw: give h0, the minimum separation" in text
    f = _wall_forces(tmp_path, x, y, f"{HAMAKER!r} walls xlo", h0=1.6e-9)
    assert f[0, 1] == pytest.approx(-float(k.vdw_force(1.6e-9, HAMAKER, MAT.diameter, wall=True)), rel=1e-10)


def test_particles_moving_into_the_cut_off_between_neighbour_builds(tmp_path):
    # The fix keeps the particles that can reach a wall's cut-off before
    # LIGGGHTS next re-neighbours. Particles start 2.2 to 3 radii from the
    # side walls (beyond the cut-off R plus the skin R) and move in, at 1.8
    # to 2.7 m/s, to gaps of about R/2 at the end: at every step each feels
    # the wall's force at its gap of that step (zero beyond the cut-off),
    # also at the steps between builds. A list without the skin's margin
    # misses them as they cross in.
    steps, dt = 100, 2.5e-7
    starts = np.array([2.2, 2.6, 3.0, 2.4, 2.8]) * R
    speeds = (starts - 0.5 * R) / (steps * dt)
    left = np.array([True, True, True, False, False])
    x = np.where(left, R + starts, D - R - starts)
    y = np.linspace(0.5e-3, 3.5e-3, x.size)
    velocities = "".join(f"set             atom {n + 1} vx {float(-s if l else s)!r} vy 0.0\n"
                         for n, (s, l) in enumerate(zip(speeds, left)))
    script = (header(D, L, MAT)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + f"timestep        {dt!r}\n" + create_particles(x, y, MAT) + velocities
              + f"fix             vdw all wall/vdw {HAMAKER!r} h0 {k.H0!r}\n"
              + "fix             integrate all nve/sphere\n"
              + "dump            d all custom 1 f.dump id x fx\n"
              + 'dump_modify     d sort id format "%d %.17g %.17g"\n'
              + f"run             {steps}\n")
    text = run_liggghts(tmp_path, script)
    snapshots = list(dump_snapshots(tmp_path / "f.dump").values())
    assert len(snapshots) == steps + 1
    builds = int(text.rsplit("Neighbor list builds =", 1)[1].split()[0])
    assert 1 <= builds < steps // 4, builds  # steps between the builds, which the margin is for
    inside = 0
    for snap in snapshots:
        gap = np.where(left, snap[:, 1] - R, D - R - snap[:, 1])
        want = k.vdw_force(gap, HAMAKER, MAT.diameter, wall=True, cutoff=R) * np.where(left, -1.0, 1.0)
        tol = 1e-10 + 4 * 2.2e-16 * D / np.maximum(gap, k.H0)
        assert np.all(np.abs(snap[:, 2] - want) <= tol * np.abs(want)), (snap[:, 2], want)
        inside += int(np.count_nonzero(want))
    assert inside > steps  # the particles spent steps inside the cut-off
    assert len(snapshots[-1]) == x.size  # none reached a wall
