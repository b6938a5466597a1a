"""LIGGGHTS restart files carry the toolkit's fix states (issue 9, the DEM
half of a checkpoint): fix pcdd/drag's lambda, its update schedule and
every per-particle column; fix riser/feed's random generator and counters
(not exercised here: no particle leaves in this short run). A run of 800
steps against 400, write_restart, read_restart, 400: the calibrated lambda
is kept (no recalibration on the later positions) and the particles agree
within round-off grown over 400 steps (measured: positions 1.1e-11 m,
velocities 2.0e-7 m/s, eps_i 2.6e-9). Not bit for bit, and not because of
the tangential contact history (the same difference with no_history): the
likeliest cause is the force sums in the contact and van der Waals lists
LIGGGHTS rebuilds at the restart, in another order."""

from __future__ import annotations

import numpy as np

from liggfoam import bench
from liggfoam.liggghts_input import Material

from liggghts_runs import dump_per_atom, run_liggghts

DUMP = ('dump            d all custom 800 final.txt id x y vx vy f_drag[1]\n'
        'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g %.17g"\n')


def test_restart_keeps_the_fix_states(tmp_path):
    full = bench._dem_input(True, True, 800, Material(), n=200, height=4e-3)
    tail = "thermo          800\nrun             800\n"
    assert full.endswith(tail)
    run_liggghts(tmp_path, full.replace(tail, DUMP + "thermo 400\nrun 800\n"), name="whole")
    (tmp_path / "final.txt").rename(tmp_path / "whole.txt")
    first = run_liggghts(tmp_path, full.replace(tail, "thermo 400\nrun 400\nwrite_restart   half.restart\n"),
                         name="first")
    # The continued run: the restart file, then every fix again (LIGGGHTS
    # restores the box, atoms, pair style and the fixes' saved state).
    settings = [line for line in full.splitlines()
                if line.startswith(("fix ", "timestep", "pair_coeff", "neighbor", "neigh_modify"))]
    resumed = ("atom_style granular\natom_modify map array\nnewton off\ncommunicate single vel yes\nunits si\n"
               "read_restart    half.restart\n" + "\n".join(settings) + "\n" + DUMP + "thermo 400\nrun 400\n")
    second = run_liggghts(tmp_path, resumed, name="second")
    assert "calibrated on" in first and "calibrated on" not in second  # lambda came from the restart
    whole, parts = dump_per_atom(tmp_path, "whole.txt"), dump_per_atom(tmp_path, "final.txt")
    assert np.array_equal(whole[:, 0], parts[:, 0])
    dx = np.abs(whole[:, 1:3] - parts[:, 1:3]).max()
    dv = np.abs(whole[:, 3:5] - parts[:, 3:5]).max()
    deps = np.abs(whole[:, 5] - parts[:, 5]).max()
    print(f"\n  after the restart: positions {dx:.3g} m, velocities {dv:.3g} m/s, eps_i {deps:.3g}")
    assert dx < 1e-9 and dv < 1e-5 and deps < 1e-7
