"""fix riser/feed: particles carried up by a uniform gas leave through the
outlet and are fed back at the bottom. Conservation law checked at every
thermo step: particles in the riser + removed - fed = initial count; the
removed mass in the G_s file equals the mass of the removed particles (to
round-off); refill keeps the count constant at every thermo step, rate
reaches its target and holds it; fed particles take the lowest free places
(no overlap), and a feed zone without room stops the run with the reason."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from liggfoam.models import drag
from liggfoam.models import kernels as k
from liggfoam.inputs.case import RunCase
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d, walls

from conftest import thermo_rows
from liggghts_runs import dump_per_atom, dump_snapshots, run_liggghts

MAT = Material()
GAS = RunCase()  # the gas's default properties
D, L, N0, DT, STEPS, WINDOW = 1.0e-3, 3.0e-3, 120, 2.5e-7, 40000, 1.0e-3


def _riser(feed_args: str, ranks: int) -> str:
    x, y = k.random_packing(N0, D, L, MAT.diameter, seed=8)
    h = 2.5 * MAT.diameter
    return (header(D, L, MAT, ghost_reach=3 * h if ranks > 1 else None)
            + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
            + walls(D, L, MAT, top=False) + f"timestep        {DT!r}\n"
            + create_particles(x, y, MAT)
            + "fix             drag all pcdd/drag gas uniform 0.0 1.5 0.0 0.0\n"
            + "fix             gravity all gravity 9.81 vector 0.0 -1.0 0.0\n"
            + f"fix             feed all riser/feed seed 7 window {WINDOW!r} {feed_args}\n"
            + "fix             integrate all nve/sphere\n" + pseudo_2d()
            + "variable        zlo equal bound(all,zmin)\nvariable        zhi equal bound(all,zmax)\n"
            + "thermo_style    custom step atoms f_feed[1] f_feed[2] f_feed[3] f_feed[4] v_zlo v_zhi\n"
            + "thermo_modify   format float %.17g\nthermo          500\n"
            + f"run             {STEPS}\n")


def _check_run(folder, text):
    rows = [[float(v) for v in r] for r in thermo_rows(text)]
    assert len(rows) == STEPS // 500 + 1
    for step, atoms, removed, fed, _mass, _feed_top, zlo, zhi in rows:
        assert atoms + removed - fed == N0, f"step {step:.0f}: {atoms} + {removed} - {fed} != {N0}"
        # pseudo-2D: every centre, fed ones included, stays in the slab's mid-plane
        assert zlo == pytest.approx(MAT.diameter / 2, rel=1e-14) and zhi == pytest.approx(MAT.diameter / 2, rel=1e-14)
    final = rows[-1]
    assert final[2] > 20, "the gas should have carried a good part of the bed out"

    removals = list(csv.DictReader(open(folder / "outlet_removed.csv")))
    assert len(removals) == final[2]
    masses = np.array([float(r["mass"]) for r in removals])
    assert np.all(np.array([float(r["y"]) for r in removals]) > L)
    np.testing.assert_allclose(masses, MAT.mass, rtol=1e-12)

    flux = list(csv.DictReader(open(folder / "outlet_flux.csv")))
    assert len(flux) == round(STEPS * DT / WINDOW)
    window_mass = sum(float(r["mass_removed"]) for r in flux)
    assert window_mass == pytest.approx(masses.sum(), rel=1e-12)
    assert final[4] == pytest.approx(masses.sum(), rel=1e-12)
    for r in flux:  # G_s = mass / (window D d_p)
        assert float(r["G_s"]) == pytest.approx(float(r["mass_removed"]) / (WINDOW * D * MAT.diameter), rel=1e-12)
    return rows


@pytest.mark.parametrize("ranks", [1, 2])
def test_refill_keeps_the_count(tmp_path, ranks):
    text = run_liggghts(tmp_path, _riser("", ranks), ranks=ranks)
    rows = _check_run(tmp_path, text)
    assert all(r[1] == N0 for r in rows), "one-for-one feeding keeps the count constant"
    # the lowest free places (f_feed[4]: the highest centre a particle was
    # fed at): the bottom of the riser, far below its top
    assert MAT.diameter / 2 < rows[-1][5] < L / 4


def test_rate_reaches_target_and_holds(tmp_path):
    target = N0 + 30
    text = run_liggghts(tmp_path, _riser(f"mode rate 1 8 {target}", 1))
    rows = _check_run(tmp_path, text)
    counts = [r[1] for r in rows]
    reached = counts.index(target)
    assert all(c == target for c in counts[reached:]), "after the target the count holds"
    assert reached * 500 >= 30 * 8, "one particle per 8 steps cannot reach the target sooner"


@pytest.mark.parametrize("ranks", [1, 2])
def test_a_chain_of_runs_keeps_the_count(tmp_path, ranks):
    """A checkpointed case is a chain of LIGGGHTS runs. A particle that
    crosses the outlet (the box top) in a run's last step is still in the
    box's atoms when the next run's set-up exchange deletes everything
    outside the box: the feed must take it out (counted, fed back) first.
    Runs of 37 steps put about one removal in ten at a set-up."""
    segment, steps = 37, 20000
    script = _riser("", ranks).replace(
        f"run             {STEPS}\n", "".join(f"run             {s} upto\n" for s in range(segment, steps + 1, segment)))
    text = run_liggghts(tmp_path, script, ranks=ranks)
    rows = [[float(v) for v in r] for r in thermo_rows(text)]
    assert rows[-1][0] == steps - steps % segment and rows[-1][2] > 50
    for step, atoms, removed, fed, *_ in rows:
        assert atoms == N0 and removed == fed, f"step {step:.0f}: {atoms} particles, {removed} removed, {fed} fed"
    removals = list(csv.DictReader(open(tmp_path / "outlet_removed.csv")))
    assert len(removals) == rows[-1][2]
    at_setup = [r for r in removals if int(r["step"]) % segment == 0]
    assert at_setup, "no particle crossed in a run's last step: the chain does not test the set-up"
    assert all(float(r["y"]) > L for r in removals)


def test_existing_output_is_not_overwritten(tmp_path):
    (tmp_path / "outlet_flux.csv").write_text("an earlier run\n")
    text = run_liggghts(tmp_path, _riser("", 1), expect_failure=True)
    assert "outlet_flux.csv exists and would be overwritten" in text
    assert (tmp_path / "outlet_flux.csv").read_text() == "an earlier run\n"


def test_a_full_zone_stops_the_run_with_the_reason(tmp_path):
    # A zone one particle high (about 18 places across 1 mm) fed 5 particles
    # every 8 steps: it fills, and the feed stops the run (no queue).
    target = N0 + 400
    text = run_liggghts(tmp_path, _riser(f"mode rate 5 8 {target} zone 0.0 {1.05 * MAT.diameter!r}", 1),
                        expect_failure=True)
    assert "no free place for fed particle" in text and "the zone is full" in text


def test_fed_particles_take_the_lowest_free_places(tmp_path):
    """60 particles fed at once into an empty bottom (the bed starts above
    1 mm): they fill the lowest band of one diameter first, then the next
    (band index never decreasing in feed order), none overlaps another
    particle, and the whole zone (the riser) is searched from the bottom."""
    x, y = k.random_packing(N0, D, L - 1.0e-3, MAT.diameter, seed=8)
    script = _riser(f"mode rate 60 1 {N0 + 60}", 1).replace(
        create_particles(*k.random_packing(N0, D, L, MAT.diameter, seed=8), MAT),
        create_particles(x, y + 1.0e-3, MAT)).replace(
        f"run             {STEPS}\n",
        "dump            all_atoms all custom 1 atoms.dump id x y\n"
        'dump_modify     all_atoms format "%d %.17g %.17g"\nrun             2\n')
    run_liggghts(tmp_path, script)
    rows = dump_per_atom(tmp_path, "atoms.dump")
    fed = rows[rows[:, 0] > N0]
    assert len(fed) == 60
    r = MAT.diameter / 2
    band = np.floor((fed[:, 2] - r) / MAT.diameter)
    assert band.min() == 0 and np.all(np.diff(band) >= 0), "lowest band first, then upwards"
    assert band.max() <= 6, "60 discs fill the lowest few bands of a 1 mm riser (about 12-18 each)"
    gaps = np.hypot(*(rows[:, None, 1:3] - rows[None, :, 1:3]).transpose(2, 0, 1))
    np.fill_diagonal(gaps, np.inf)
    assert gaps[rows[:, 0] > N0].min() >= MAT.diameter * (1 - 1e-12), "no overlap"


def test_fed_particles_start_with_the_feed_velocity(tmp_path):
    # mode rate: one particle every 8 steps, fed at vy = 0.3 m/s; one step
    # after insertion gravity and a 1.5 m/s gas have changed that by < 1e-3 m/s.
    script = _riser(f"mode rate 1 8 {N0 + 5} velocity 0.0 0.3", 1).replace(
        f"run             {STEPS}\n",
        "dump            fed all custom 1 fed.dump id vy\nrun             48\n")
    run_liggghts(tmp_path, script)
    fed = {}
    for rows in dump_snapshots(tmp_path / "fed.dump").values():
        for atom, vy in rows:
            if atom > N0:
                fed.setdefault(int(atom), float(vy))  # first appearance
    assert len(fed) == 5
    for vy in fed.values():
        assert vy == pytest.approx(0.3, abs=1e-3)


def test_inserted_particles_get_the_porosity_of_their_neighbourhood(tmp_path):
    # Particles fed every 5 steps get eps_i between the full updates (every
    # 8 steps) from their own sums: each must equal the reference PCDD
    # porosity of the dumped positions at the step it appears (1e-9).
    script = _riser(f"mode rate 1 5 {N0 + 12}", 1).replace(
        f"run             {STEPS}\n",
        "dump            all_atoms all custom 1 atoms.dump id x y f_drag[1]\n"
        'dump_modify     all_atoms format "%d %.17g %.17g %.17g"\nrun             64\n')
    text = run_liggghts(tmp_path, script)
    lam = float(text.split("fix pcdd/drag: lambda = ")[1].split()[0])
    seen, checked = set(), 0
    for step, rows in dump_snapshots(tmp_path / "atoms.dump").items():
        ids = rows[:, 0].astype(int)
        reference = k.pcdd_porosity(rows[:, 1], rows[:, 2], MAT.diameter, 2.5 * MAT.diameter, lam,
                                    width=D, mirror="walls")
        for n in np.flatnonzero(ids > N0):
            if ids[n] in seen:
                continue
            seen.add(ids[n])
            assert rows[n, 3] == pytest.approx(reference[n], abs=1e-9), f"id {ids[n]} at step {step}"
            checked += 1 if step % 8 else 0
    assert len(seen) == 12 and checked >= 8, "most insertions fall between full updates"


@pytest.mark.parametrize("ranks", [1, 2])
def test_binned_sums_and_the_drag_while_particles_move_and_are_fed(tmp_path, ranks):
    # fix pcdd/drag bins the particles afresh at every update, and keeps
    # the drag's per-step inputs in columns between updates. Here the gas
    # carries the bed up, the particles start with random velocities, and
    # particles leave and are fed back between updates, move between slots
    # (on one rank LIGGGHTS sorts them every 20 steps) or between ranks:
    # - at every full update eps_i of every particle must equal the
    #   reference PCDD porosity of the positions at that step (1e-12),
    #   whichever bins the particles and their images fell into;
    # - at every step the drag of every particle must equal the reference
    #   law at its eps_i and its slip of that step (1e-11: the Re^p series'
    #   4e-13, and the half-step velocity taken back from the dumped one and
    #   the force), whichever slot it holds.
    # The feed acts at the end of a step, after the forces: an update's
    # particles are those dumped at the step before.
    steps, u_gas = 4000, 5.0
    columns = "id x y f_drag[1] vx vy fx fy f_drag[2] f_drag[3]"
    script = _riser("mode refill", ranks).replace(
        "gas uniform 0.0 1.5 0.0 0.0",
        f"rho_g {GAS.rho_gas!r} mu_g {GAS.mu_gas!r} gas uniform 0.0 {u_gas!r} 0.0 0.0").replace(
        f"run             {STEPS}\n",
        ("atom_modify     sort 20 0.0\n" if ranks == 1 else "")
        # Random in-plane velocities of about 0.5 m/s (LIGGGHTS takes only
        # seeds from its list of primes): neighbours change between updates.
        + "variable        vx atom normal(0.0,0.5,15485863)\nvariable        vy atom normal(0.0,0.5,32452843)\n"
        + "velocity        all set v_vx v_vy 0.0 units box\n"
        f"dump            all_atoms all custom 1 atoms.dump {columns}\n"
        + 'dump_modify     all_atoms format "%d' + " %.17g" * 9 + '"\n'  # (LIGGGHTS's sort id overruns once ids exceed the count)
        + f"run             {steps}\n")
    text = run_liggghts(tmp_path, script, ranks=ranks)
    lam = float(text.split("fix pcdd/drag: lambda = ")[1].split()[0])
    fed = float(thermo_rows(text)[-1][3])
    snapshots = dump_snapshots(tmp_path / "atoms.dump")
    compared = 0
    for step in range(8, steps + 1, 8):
        rows, before = snapshots[step], snapshots[step - 1]
        if len(rows) != len(before) or np.any(rows[:, 0] != before[:, 0]):
            continue  # the feed changed the set after this step's forces
        reference = k.pcdd_porosity(rows[:, 1], rows[:, 2], MAT.diameter, 2.5 * MAT.diameter, lam,
                                    width=D, mirror="walls")
        np.testing.assert_allclose(rows[:, 3], reference, rtol=1e-12, atol=0, err_msg=f"step {step}")
        compared += 1
    updates = steps // 8
    assert compared > updates // 2
    assert fed >= 10, "particles should have been fed back between updates"

    # The drag: the velocity the forces saw is the half step's, v - dt/(2m) f.
    half_step = 0.5 * DT / MAT.mass
    checked = 0
    for step in range(1, steps + 1):
        rows = snapshots[step]
        rows = rows[rows[:, 3] >= 0.0]  # fed at this step's end: no eps_i yet
        v = rows[:, 4:6] - half_step * rows[:, 6:8]
        want = drag.DragChoice().force(np.array([0.0, u_gas]), v, rows[:, 3], MAT.diameter,
                                       GAS.rho_gas, GAS.mu_gas)
        np.testing.assert_allclose(rows[:, 8:10], want, rtol=1e-11, atol=0, err_msg=f"step {step}")
        checked += len(rows)
    assert checked >= steps * N0


# --- A particle above the outlet waits for LIGGGHTS's re-neighbouring ---

CROSSING_STEP = 101  # the first step with the centre above the outlet (below)


def _one_rising_particle(feed_args: str, skin: float) -> str:
    """One particle rising at 1 m/s (no gravity, no gas) whose centre
    crosses the outlet (the box top) in step 101: it starts 100.5 steps of
    motion below it."""
    v = 1.0
    y0 = L - (CROSSING_STEP - 0.5) * v * DT
    return (header(D, L, MAT, skin=skin)
            + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
            + walls(D, L, MAT, top=False) + f"timestep        {DT!r}\n"
            + create_particles([D / 2], [y0], MAT)
            + f"velocity        all set 0.0 {v!r} 0.0 units box\n"
            + f"fix             feed all riser/feed seed 7 {feed_args}\n"
            + "fix             integrate all nve/sphere\n" + pseudo_2d().replace("velocity        all set NULL NULL 0.0 units box\n", "")
            + "thermo_style    custom step atoms f_feed[1] f_feed[2]\nthermo          50\nrun             400\n")


def _removal_steps(folder) -> list[int]:
    return [int(r["step"]) for r in csv.DictReader(open(folder / "outlet_removed.csv"))]


@pytest.mark.parametrize("wait", [0, 40])
def test_a_crossed_particle_is_removed_wait_steps_after_its_crossing(tmp_path, wait):
    """A skin of 5 mm: LIGGGHTS would not re-neighbour for the particle's
    motion within the run, so the fix's own request decides: the removal
    is at the step after the crossing step plus `wait`, and the particle is
    fed back then (the count holds at every thermo row)."""
    text = run_liggghts(tmp_path, _one_rising_particle(f"wait {wait}", skin=5e-3))
    assert _removal_steps(tmp_path) == [CROSSING_STEP + wait + 1]
    rows = [[float(v) for v in r] for r in thermo_rows(text)]
    assert all(r[1] == 1 for r in rows)
    assert rows[-1][2] == 1 and rows[-1][3] == 1


def test_a_crossed_particle_goes_at_liggghts_own_reneighbouring(tmp_path):
    """A skin of 60 um: LIGGGHTS re-neighbours once the particle has moved
    half of it (30 um = 120 steps of 0.25 um), 19 steps after the crossing,
    well inside a wait of 200 steps: the removal is at that build."""
    run_liggghts(tmp_path, _one_rising_particle("wait 200", skin=6e-5))
    (step,) = _removal_steps(tmp_path)
    assert 119 <= step <= 122, step


def test_a_negative_wait_is_refused_by_name(tmp_path):
    text = run_liggghts(tmp_path, _one_rising_particle("wait -1", skin=5e-3), expect_failure=True)
    assert "wait must be >= 0 steps" in text
