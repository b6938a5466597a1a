"""Rolling resistance (case key rolling_friction, LIGGGHTS's cdt model on
pair gran and the walls): a particle held to a side wall by its van der
Waals attraction, launched along the wall, first slides until friction
makes it roll (at 5/7 of its speed), then rolls. Without rolling
resistance it rolls on at that speed forever, whatever the attraction;
with mu_r the torque mu_r R F_n (F_n the contact force that balances the
attraction, H_a d / (12 H0^2)) slows it at mu_r F_n / (m + I / R^2) =
mu_r F_n / (1.4 m). Checked to 1 % over 1 ms of rolling."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d, walls

from liggghts_runs import run_liggghts

D, L, HAMAKER, DT = 2.5e-3, 4e-3, 1e-20, 2.5e-7


def _rolling_speeds(folder, rolling_friction: float) -> np.ndarray:
    """(step, vy, omega_z) every 400 steps of a particle at rest on the wall
    x = 0 given vy = 1 m/s."""
    mat = Material(rolling_friction=rolling_friction)
    radius = mat.diameter / 2
    load = float(k.vdw_force(0.0, HAMAKER, mat.diameter, wall=True))
    x = np.array([radius - load / mat.kn])  # the overlap that balances the attraction
    script = (header(D, L, mat) + f"pair_style      gran {mat.contact_model}\npair_coeff      * *\n"
              + walls(D, L, mat) + f"fix             wallvdw all wall/vdw {HAMAKER!r} h0 {k.H0!r} walls xlo xhi\n"
              + f"timestep        {DT!r}\n" + create_particles(x, np.array([2.0e-3]), mat)
              + "set             atom 1 vy 1.0\n"
              + "fix             integrate all nve/sphere\n" + pseudo_2d()
              + "dump            d all custom 400 roll.dump id vy omegaz\n"
              + 'dump_modify     d format "%d %.12g %.12g"\n'
              + "run             8000\n")
    run_liggghts(folder, script)
    blocks = (folder / "roll.dump").read_text().split("ITEM: TIMESTEP\n")[1:]
    return np.array([[float(b.splitlines()[0]), *map(float, b.splitlines()[-1].split()[1:])] for b in blocks])


def test_without_rolling_resistance_an_attracted_particle_rolls_on(tmp_path):
    rows = _rolling_speeds(tmp_path, 0.0)
    rolling = rows[rows[:, 0] >= 2000]
    # 5/7 of the launch speed (less 3e-4 to the tangential damping while it slips)
    assert rolling[:, 1] == pytest.approx(5.0 / 7.0, rel=1e-3)
    assert np.ptp(rolling[:, 1]) < 1e-6 * rolling[0, 1]  # and on at that speed
    radius = Material().diameter / 2
    # rolling, not sliding (the contact point lies an overlap, 1e-3 R, inside the radius)
    assert rolling[:, 2] * radius == pytest.approx(rolling[:, 1], rel=2e-3)


@pytest.mark.parametrize("rolling_friction", [0.02, 0.05])
def test_rolling_resistance_slows_it_at_the_torque_rate(tmp_path, rolling_friction):
    mat = Material(rolling_friction=rolling_friction)
    rows = _rolling_speeds(tmp_path, rolling_friction)
    load = float(k.vdw_force(0.0, HAMAKER, mat.diameter, wall=True))
    want = rolling_friction * load / (1.4 * mat.mass)
    a, b = (rows[rows[:, 0] == step][0] for step in (2000, 6000))
    got = (a[1] - b[1]) / ((b[0] - a[0]) * DT)
    assert got == pytest.approx(want, rel=0.01)
