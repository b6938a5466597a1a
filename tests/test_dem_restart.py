"""LIGGGHTS restart files carry the toolkit's fix states (the DEM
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

from liggfoam.bench.dem_steps import dem_input
from liggfoam.inputs.liggghts_pieces import Material

from liggghts_runs import dump_per_atom, run_liggghts

DUMP = ('dump            d all custom 800 final.txt id x y vx vy f_drag[1]\n'
        'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g %.17g"\n')


def test_restart_keeps_the_fix_states(tmp_path):
    full = dem_input(True, True, 800, Material(), n=200, height=4e-3)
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


def test_a_coupled_dem_run_continues_from_its_restart_file(tmp_path):
    """liggghts-pcdd coupled to a CFD peer whose gas changes every step:
    1600 DEM steps in one run against 800, write_restart, and 800 more from
    the restart file against a peer that goes on from exchange 100. The
    continued run picks up the exchange count (its next frame is step 101,
    which the peer checks), replays the forces of its first step and keeps
    the drag average and the update schedule, so it follows the
    uninterrupted run within round-off grown over 800 steps (measured:
    positions 3.3e-11 m, velocities 3.4e-7 m/s, against gas steps of 2e-3
    m/s between exchanges)."""
    import threading

    from liggfoam.inputs.case import load_case
    from liggfoam.runs.run_folder import prepare_run

    from test_coupled_run import SMOKE, _StepGas, _hello, _run_dem

    case = load_case(SMOKE, {"end_time": 0.4e-3, "dump_every": 800})
    hello = _hello(case)

    def run_against(name, text, start_step=0):
        run_dir = prepare_run(case, tmp_path / name)
        (run_dir / "dem" / "in.liggghts").write_text(text)
        peer = _StepGas(hello, 0)
        address = text.split("couple/socket ", 1)[1].split()[0]
        result = {}
        t = threading.Thread(target=lambda: result.update(last=peer.serve(address, timeout=30, start_step=start_step)))
        t.start()
        dem = _run_dem(run_dir)
        t.join(60)
        assert dem.returncode == 0, dem.stdout[-2000:]
        return run_dir, result.get("last")

    whole_text = case.liggghts_input(f"unix:{tmp_path}/a.sock")
    run_line = f"run             {case.dem_steps}\n"
    assert whole_text.endswith(run_line)
    whole, last = run_against("whole", whole_text)
    assert last == 200
    first_text = case.liggghts_input(f"unix:{tmp_path}/b.sock").replace(
        run_line, f"run             800\nwrite_restart   {tmp_path}/half.restart\n")
    first, last = run_against("first", first_text)
    assert last == 100
    # The continued input: the restart file, every setting that is not in it,
    # riser/feed appending to its files.
    keep = ("fix ", "timestep", "pair_coeff", "neighbor", "neigh_modify", "variable", "thermo", "dump", "communicate")
    lines = [line for line in case.liggghts_input(f"unix:{tmp_path}/c.sock").splitlines() if line.startswith(keep)]
    lines = [line + " append yes" if " riser/feed " in line else line for line in lines]
    resumed = ("atom_style granular\natom_modify map array\nnewton off\nunits si\n"
               f"read_restart    {tmp_path}/half.restart\n" + "\n".join(lines) + "\nrun             800\n")
    second, last = run_against("second", resumed, start_step=100)
    assert last == 200
    from test_coupled_run import _dump_rows
    a, b = _dump_rows(whole)[1600], _dump_rows(second)[1600]
    assert np.array_equal(a[:, 0], b[:, 0])
    dx, dv = np.abs(a[:, 1:3] - b[:, 1:3]).max(), np.abs(a[:, 3:5] - b[:, 3:5]).max()
    print(f"\n  continued coupled run at step 1600: positions {dx:.3g} m, velocities {dv:.3g} m/s")
    assert dx < 1e-9 and dv < 1e-4


def test_pcddfoam_continues_from_a_time_folder(tmp_path):
    """pcddFoam started from the time folder of step 10 (written in full
    precision) goes on with exchange 11 and answers steps 11-20 as the
    uninterrupted run did (a fixed bed from the Python DEM peer): measured
    bit for bit, asserted to 1e-12 relative. (Found on the way: the inlet's superficial velocity was taken
    from the start time's U, which in a later time folder holds u0/eps: now
    from 0/U.)"""
    import shutil

    from liggfoam.models import kernels as k
    from liggfoam.inputs.case import load_case
    from liggfoam.runs.run_folder import prepare_run
    from liggfoam.coupling.peers import FixedBedDem

    from test_coupled_run import SMOKE, _dem_hello, _pcddfoam_listening

    case = load_case(SMOKE, {"end_time": 20 * 2e-6, "cfd_write_every": 10})
    x, y = k.random_packing(150, case.width, case.height, case.diameter, seed=5)
    force = np.tile([0.0, -2e-9, 0.0], (150, 1))

    def serve(run_dir, address, start):
        cfd = _pcddfoam_listening(run_dir, address)
        replies = FixedBedDem(_dem_hello(case), x, y, case.diameter / 2, force).run(address, 20, timeout=10,
                                                                                    start_step=start)
        assert cfd.wait(30) == 0, (run_dir / "cfd" / "log.pcddFoam").read_text()[-2000:]
        return replies

    whole_dir = prepare_run(case, tmp_path / "whole")
    whole = serve(whole_dir, f"unix:{tmp_path}/w.sock", 0)
    # The continued run: the case with the time folder of step 10, started there.
    part_dir = prepare_run(case, tmp_path / "part")
    ten = next(d for d in (whole_dir / "cfd").iterdir() if d.is_dir() and d.name.startswith("2e-05")
               or d.name == "2e-05")
    shutil.copytree(ten, part_dir / "cfd" / ten.name)
    control = part_dir / "cfd" / "system" / "controlDict"
    text = control.read_text()
    control.write_text(text.replace("startTime       0;", f"startTime       {ten.name};"))
    assert f"startTime       {ten.name};" in control.read_text()
    part = serve(part_dir, f"unix:{tmp_path}/p.sock", 10)
    assert [r.step for r in part] == list(range(11, 21))
    worst = 0.0
    for a, b in zip(whole[10:], part):
        for name in ("u", "gradp", "eps_cell", "eps_field"):
            diff = np.abs(a.find(name).data - b.find(name).data).max()
            worst = max(worst, diff / max(1.0, np.abs(a.find(name).data).max()))
    print(f"\n  continued pcddFoam, steps 11-20: largest relative difference {worst:.3g}")
    assert worst <= 1e-12
