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

from liggghts_runs import dump_per_atom, run_liggghts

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
