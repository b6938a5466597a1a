"""The periodic riser (riser = "periodic"): the seam and the mean-flow drive.

Independent values: the same disc or neighbourhood away from the seam (the
PAF porosity and the PCDD kernel sums are translation invariant along a
period, 1e-12), the reference kernels with their periodic images (1e-10),
plane Poiseuille flow for the drive of a gas-only periodic channel, and the
period's momentum balance and the homogeneous law for a coupled run."""

from __future__ import annotations

import csv
import math
import time

import numpy as np
import pytest

from liggfoam.analysis import compare, periodic, post
from liggfoam.base.foam_io import read_internal_field, time_folders
from liggfoam.models import drag
from liggfoam.models import kernels as k
from liggfoam.runs import run_outputs
from liggfoam.inputs.case import RunCase, load_case
from liggfoam.inputs.foam_case import GasCase, mesh_case, run_gas_solver, write_case
from liggfoam.runs.launch import run
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d
from liggfoam.base import paths

from liggghts_runs import dump_snapshots, run_liggghts

MAT = Material()
R = MAT.diameter / 2
H = 2.5 * MAT.diameter
LATTICE = 400  # particles of the coupled run: 20 x 20


# --- the case -----------------------------------------------------------------------

def test_the_periodic_case_holds_case_1s_inventory_per_length():
    case = load_case(paths.CASES / "periodic")
    assert case.riser == "periodic" and case.height == pytest.approx(0.01)
    assert case.n_particles == 2058  # 8230 x 10/40, rounded half up
    assert case.problems() == []
    assert RunCase(riser="periodic", height=0.01, solid_fraction=0.1).n_particles == round(
        0.1 * 2.5e-3 * 0.01 / (math.pi * R * R))
    text = case.liggghts_input("unix:/tmp/x")
    assert "boundary        f p f" in text and "riser/feed" not in text and "yplane" not in text


@pytest.mark.parametrize("key, value, message", [
    ("n_particles", 3000, "n_particles: a periodic riser's inventory comes from solid_fraction (2058"),
    ("feed_mode", "rate", "feed_mode: a periodic riser has no feed and no outlet"),
    ("mirror", "walls+bottom", "mirror: a periodic riser has no bottom wall"),
    ("dem_ranks", 2, "dem_ranks: a periodic riser runs LIGGGHTS on one rank"),
    ("pressure_solver", "direct", "pressure_solver: direct solves a banded matrix"),
    ("height", 1e-3, "height: a period of 0.001 m is shorter than four PCDD kernel reaches"),
    ("riser", "closed", "riser: must be one of open, periodic"),
])
def test_what_a_periodic_riser_cannot_take_is_named(key, value, message):
    values = {"riser": "periodic", "height": 0.01, "ny": 40, "probe_height": 0.005125, key: value}
    problems = RunCase(**values).problems()
    assert any(p.startswith(message) for p in problems), problems


# --- the seam: PAF ------------------------------------------------------------------

def test_reference_paf_of_a_disc_cut_by_the_seam():
    xe, ye = np.linspace(0, 2.5e-3, 11), np.linspace(0, 1e-2, 41)
    dy = ye[1]
    for y_seam in (0.3 * R, 1e-2 - 0.3 * R, -0.2 * R):
        cut = k.paf_solid_fraction([1.31e-3], [y_seam], R, xe, ye, periodic=True)
        away = k.paf_solid_fraction([1.31e-3], [y_seam + 7 * dy], R, xe, ye, periodic=True)
        np.testing.assert_allclose(np.roll(cut, 7, axis=1), away, rtol=0, atol=1e-12)
        assert cut.sum() * dy * xe[1] == pytest.approx(math.pi * R * R, rel=1e-12)
        assert np.count_nonzero(cut[:, 0]) and np.count_nonzero(cut[:, -1])  # both ends
    # an open grid keeps only the part inside
    open_ = k.paf_solid_fraction([1.31e-3], [0.3 * R], R, xe, ye)
    assert open_.sum() < 0.7 * cut.sum()


def _paf_of_one_disc(folder, y):
    case = GasCase(riser="periodic", height=0.01, probe_every=0, ny=40, particle_source="file", cfd_dt=2e-6,
                   end_time=2e-6, cfd_write_every=1)
    case_dir = write_case(folder, case)
    np.savetxt(case_dir / "constant" / "particles", [[1.31e-3, y, R]], fmt="%.17g")
    mesh_case(case_dir)
    run_gas_solver(case_dir)
    last = time_folders(case_dir)[-1][1]
    return np.asarray(read_internal_field(last / "eps2D")).reshape(case.ny, case.nx).T, case


def test_pcddfoam_paf_of_a_disc_cut_by_the_seam(tmp_path, pcdd_foam):
    """pcddFoam on a periodic mesh: the porosity of a disc across the seam
    equals that of the same disc seven rows up (1e-12), and the reference
    kernel's (1e-12)."""
    dy = 0.01 / 40
    cut, case = _paf_of_one_disc(tmp_path / "cut", 0.3 * R)
    away, _ = _paf_of_one_disc(tmp_path / "away", 0.3 * R + 7 * dy)
    np.testing.assert_allclose(np.roll(cut, 7, axis=1), away, rtol=0, atol=1e-12)
    assert (cut[:, -1] < 1).any() and (cut[:, 0] < 1).any()
    want = 1 - k.paf_solid_fraction([1.31e-3], [0.3 * R], R, np.linspace(0, case.width, 11),
                                    np.linspace(0, case.height, 41), periodic=True)
    np.testing.assert_allclose(cut, want, rtol=0, atol=1e-12)


# --- the seam: PCDD -----------------------------------------------------------------

WIDTH, PERIOD = 1.5e-3, 3e-3


def _periodic_porosity_input(x, y, extra="", steps=0, dump_every=1, gas_vy=0.0, velocity=None):
    script = (header(WIDTH, PERIOD, MAT, periodic_y=True)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + "timestep        2.5e-7\n"
              + create_particles(x, y, MAT)
              + f"fix             drag all pcdd/drag h {H!r} gas uniform 0.0 {gas_vy!r} 0.0 0.0 {extra}\n"
              + "fix             integrate all nve/sphere\n" + pseudo_2d()
              + (f"velocity        all set 0.0 {velocity!r} 0.0 units box\n" if velocity is not None else "")
              + f"dump            d all custom {dump_every} eps.dump id y vy f_drag[1]\n"
              + 'dump_modify     d sort id format "%d %.17g %.17g %.17g"\n'
              + "thermo_style    custom step atoms f_drag\nthermo_modify   format float %.17g\n"
              + f"run             {steps}\n")
    return script


def _dumps(folder):
    """Every snapshot of eps.dump: {step: rows (id, y, vy, eps)}."""
    return dump_snapshots(folder / "eps.dump")


@pytest.fixture(scope="module")
def random_slab():
    x, y = k.random_packing(240, WIDTH, PERIOD, MAT.diameter, seed=5)
    return x, y


def test_pcdd_porosity_across_the_seam_is_the_shifted_configurations(tmp_path, random_slab):
    """The kernel sums of a periodic slab equal those of the same slab shifted
    by half a period (the seam then cuts other neighbourhoods) to 1e-12, and
    the reference kernels' with the periodic images (1e-10)."""
    x, y = random_slab
    shifted = np.mod(y + PERIOD / 2, PERIOD)
    eps = {}
    for name, ys in (("plain", y), ("shifted", shifted)):
        folder = tmp_path / name
        folder.mkdir()
        run_liggghts(folder, _periodic_porosity_input(x, ys, "mirror walls lambda 1.0"))
        eps[name] = _dumps(folder)[0][:, 3]
    np.testing.assert_allclose(eps["plain"], eps["shifted"], rtol=0, atol=1e-12)
    want = k.pcdd_porosity(x, y, MAT.diameter, H, 1.0, width=WIDTH, mirror="walls", period=PERIOD)
    np.testing.assert_allclose(eps["plain"], want, rtol=1e-10)
    without = k.pcdd_porosity(x, y, MAT.diameter, H, 1.0, width=WIDTH, mirror="walls")
    seam = (y < 3 * H) | (y > PERIOD - 3 * H)
    assert (without[seam] > want[seam] + 1e-3).any(), "the seam's neighbours count"


def test_a_slab_crossing_the_seam_keeps_its_velocity_and_porosity(tmp_path, random_slab):
    """The slab moving up at 2 m/s in gas of the same velocity (no drag), no
    gravity: in 1600 steps every particle moves 0.8 mm, a quarter of them
    across the seam; each keeps its velocity exactly and its eps_i to 1e-12
    (the neighbourhoods move with it)."""
    x, y = random_slab
    run_liggghts(tmp_path, _periodic_porosity_input(x, y, "mirror walls lambda 1.0", steps=1600, dump_every=400,
                                                    gas_vy=2.0, velocity=2.0))
    snaps = _dumps(tmp_path)
    first, last = snaps[0], snaps[1600]
    crossed = last[:, 1] < first[:, 1]  # wrapped to the bottom
    assert crossed.sum() > 30
    np.testing.assert_array_equal(last[:, 2], 2.0)
    for step, rows in snaps.items():
        np.testing.assert_allclose(rows[:, 3], first[:, 3], rtol=0, atol=1e-12, err_msg=f"step {step}")


# --- the drive: a gas-only periodic channel -------------------------------------------

def _poiseuille_discrete(nx: int, width: float, mean: float, mu: float) -> float:
    """-dp/dy [Pa/m] that drives a mean velocity `mean` through the finite-volume
    Laplacian of nx cells with no-slip walls (wall gradient over half a cell)."""
    dx = width / nx
    a = np.zeros((nx, nx))
    for i in range(nx):
        for j, coeff in ((i - 1, 1.0), (i + 1, 1.0)):
            if 0 <= j < nx:
                a[i, j] += coeff
                a[i, i] -= coeff
            else:
                a[i, i] -= 2.0  # the wall half a cell away
    u_per_gradient = np.linalg.solve(mu * a / dx**2, -np.ones(nx))
    return mean / u_per_gradient.mean()


def test_the_drive_of_a_periodic_channel_is_plane_poiseuille(tmp_path, pcdd_foam):
    """Gas alone in the periodic riser at u0 = 0.05 m/s (Re 7): once developed
    (sixteen viscous times (D/pi)^2 / nu) the drive holds the superficial
    velocity at u0 (1e-9) with the pressure gradient of plane Poiseuille flow
    plus the gas's weight: the finite-volume system's to 1e-6, the analytic
    12 mu u0 / D^2 to the discretisation's 0.7 %."""
    u0, nx, width = 0.05, 10, 2.5e-3
    case = GasCase(riser="periodic", width=width, height=2.5e-3, probe_every=0, nx=nx, ny=4, inlet_velocity=u0,
                   cfd_dt=2e-4, end_time=0.8, cfd_write_every=4000, dem_dt=2e-4)
    case_dir = write_case(tmp_path / "channel", case)
    mesh_case(case_dir)
    run_gas_solver(case_dir)
    drive = periodic.drive_series(case_dir)
    assert drive["superficial"][-1] == pytest.approx(u0, rel=1e-9)
    weight = case.rho_gas * case.gravity
    discrete = _poiseuille_discrete(nx, width, u0, case.mu_gas)
    assert -drive["dpdy"][-1] == pytest.approx(discrete + weight, rel=1e-6)
    analytic = 12 * case.mu_gas * u0 / width**2
    assert -drive["dpdy"][-1] == pytest.approx(analytic + weight, rel=7e-3)
    assert abs(discrete / analytic - 1) > 1e-3  # the two are not the same number
    # the walls' force on the gas balances the drive less the weight
    volume = width * case.height * case.diameter
    assert -drive["wall_force_gas"][-1] / volume == pytest.approx(-drive["dpdy"][-1] - weight, rel=1e-6)


# --- a coupled periodic run -------------------------------------------------------------

@pytest.fixture(scope="module")
def periodic_run(tmp_path_factory):
    """A short periodic riser, 2.5 x 2.5 mm (10 x 10 cells), 400 particles
    on a lattice (2 x 2 in every cell: a homogeneous suspension of slab solid
    fraction 0.147), u0 = 1.7 m/s, to 0.08 s: the solids reach their
    developed velocity in about 0.05 s."""
    out = tmp_path_factory.mktemp("periodic") / "run"
    case = load_case(paths.CASES / "periodic", {
        "height": 2.5e-3, "ny": 10, "probe_height": 1.125e-3, "end_time": 0.08, "average_from": 0.05,
        "packing": "lattice", "solid_fraction": LATTICE * math.pi * R * R / 2.5e-3**2,
        "dump_every": 4000, "cfd_write_every": 500, "thermo_every": 800, "probe_every": 0,
        "coupling_schedule": "overlapped"})
    started = time.monotonic()
    summary = run(case, out, echo=lambda *a, **kw: None)
    assert summary["status"] == "complete", summary.get("messages")
    summary["_seconds"] = time.monotonic() - started
    return out, case, post.post_run(out)


def test_a_periodic_run_keeps_its_count_and_holds_u0(periodic_run):
    out, case, summary = periodic_run
    assert case.n_particles == LATTICE
    table = run_outputs.thermo_table((out / "dem" / "log.liggghts").read_text())
    np.testing.assert_array_equal(table["particles"], LATTICE)
    drive = periodic.drive_series(out / "cfd")
    settled = periodic.settling_steps(drive["superficial"], drive["target"])
    assert settled is not None and settled <= 5, settled
    after = drive["superficial"][settled:]
    assert np.abs(after / case.inlet_velocity - 1).max() < 5e-3
    assert summary["developed"]["superficial_worst_relative_error"] < 5e-3


def test_the_periods_momentum_balance(periodic_run):
    """Over the stationary window (the run's second half: the solids' momentum
    rate below a tenth of their weight) the driving pressure gradient's force
    on gas and solids carries both phases' weight and the walls' hold (5 %);
    with the solids' momentum rate it balances over any window, the
    start-up's included (5 %)."""
    out, case, summary = periodic_run
    balance = summary["developed"]["momentum_balance"]
    assert balance["drive_over_weight_and_walls"] == pytest.approx(1.0, abs=0.05), balance
    assert abs(balance["solids_momentum_rate_N_m3"]) < 0.1 * balance["weight_solids_N_m3"]
    assert balance["drive_over_weight_walls_and_acceleration"] == pytest.approx(1.0, abs=0.05), balance
    assert balance["wall_hold_particles_N_m3"] > 0 and balance["wall_hold_gas_N_m3"] > 0
    snapshots = run_outputs.complete_snapshots(out)
    fields = run_outputs.complete_field_times(out)
    early, _ = periodic.developed_flow(case, out, snapshots, fields, 0.002, 0.012)
    start_up = early["momentum_balance"]
    assert start_up["solids_momentum_rate_N_m3"] > 0.2 * start_up["weight_solids_N_m3"]  # accelerating
    assert start_up["drive_over_weight_walls_and_acceleration"] == pytest.approx(1.0, abs=0.05), start_up


def test_a_homogeneous_suspension_has_a_heterogeneity_index_of_one(periodic_run):
    """At 1 ms (the lattice moving at a tenth of the gas's speed, no clusters)
    the mean drag over the law at the mean state is 1 within what the
    particles' own states depart from the mean state, taken through the
    law's derivatives: the first-order terms (f_eps/f)(<eps_i> - eps_bar) and
    (f_s/f)(<s_i> - s_bar) (the walls' slower gas) and the second-order ones
    1/2 (f''/f) Var, three times over, plus 0.5 %; and that bound is itself
    small (a homogeneous suspension: below 5 %)."""
    out, case, _ = periodic_run
    at = 1e-3
    snapshots = [(s, p) for s, p in run_outputs.complete_snapshots(out) if abs(s * case.dem_dt - at) < 1e-12]
    fields = [(t, f) for t, f in run_outputs.complete_field_times(out) if abs(t - at) < 1e-12]
    assert len(snapshots) == 1 and len(fields) == 1
    early, _ = periodic.developed_flow(case, out, snapshots, fields, 0.5 * at, at)
    index = early["heterogeneity"]["index_mean_state"]

    parts = run_outputs.read_particles(snapshots[0][1], case.dem_dt)
    cells = run_outputs.read_cells(fields[0][1], case.nx, case.ny)
    j, i = run_outputs.particle_cells(parts, case.nx, case.ny, case.width, case.height)
    slip = cells.u[j, i, 1] - parts["vy"]
    assert early["particle_mean_slip_m_s"] == pytest.approx(slip.mean(), rel=1e-12)
    eps_bar = early["heterogeneity"]["law_porosity"]
    slip_bar = case.inlet_velocity / early["gas_mean_porosity"] - parts["vy"].mean()

    def law(s, e):
        return float(periodic.law_drag(case.drag_choice, s, e, case.diameter, case.rho_gas, case.mu_gas))
    f0, de, ds = law(slip_bar, eps_bar), 1e-3, 1e-3 * slip_bar
    d_eps = (law(slip_bar, eps_bar + de) - law(slip_bar, eps_bar - de)) / (2 * de) / f0
    d_slip = (law(slip_bar + ds, eps_bar) - law(slip_bar - ds, eps_bar)) / (2 * ds) / f0
    dd_eps = (law(slip_bar, eps_bar + de) - 2 * f0 + law(slip_bar, eps_bar - de)) / de**2 / f0
    dd_slip = (law(slip_bar + ds, eps_bar) - 2 * f0 + law(slip_bar - ds, eps_bar)) / ds**2 / f0
    spread = (abs(d_eps * (parts["eps"].mean() - eps_bar)) + abs(d_slip * (slip.mean() - slip_bar))
              + abs(0.5 * dd_eps * parts["eps"].var()) + abs(0.5 * dd_slip * slip.var()))
    assert spread < 0.05, spread
    assert abs(index - 1) < 3 * spread + 0.005, (index, spread)
    # the index fails on a wrong homogeneous porosity: the cell's instead of the PCDD one
    cell_eps = periodic.homogeneous_porosity(drag.DragChoice(porosity="cell"),
                                             case.n_particles * math.pi * R * R / (case.width * case.height),
                                             case.eps_min)
    assert abs(early["heterogeneity"]["mean_drag_N"] / law(slip_bar, cell_eps) - 1) > 3 * spread + 0.005
    # and at the particles' own states the law gives their drag (no correction)
    assert early["heterogeneity"]["index_own_state"] == pytest.approx(1.0, abs=0.02)


def test_compare_shows_the_developed_flow(periodic_run, tmp_path):
    """liggfoam compare of a periodic run: its row holds the developed flow as
    post/summary.json gives it (not an outlet's flux, which it has none of),
    and the developed figures are drawn."""
    out, _, summary = periodic_run
    compare.compare([out], tmp_path / "cmp")
    row = next(csv.DictReader(open(tmp_path / "cmp" / "compare.csv")))
    developed = summary["developed"]
    for column, want in (("developed_G_s_slab", developed["G_s_slab"]),
                         ("developed_G_s_slab_second_half", developed["G_s_slab_halves"][1]),
                         ("mean_slip", developed["mean_slip_m_s"]),
                         ("heterogeneity_index", developed["heterogeneity"]["index_mean_state"]),
                         ("drive_over_weight_and_walls",
                          developed["momentum_balance"]["drive_over_weight_and_walls"])):
        assert float(row[column]) == pytest.approx(want, rel=1e-9), column
    assert "G_s_mean" not in row
    assert (tmp_path / "cmp" / "periodic_solids.png").stat().st_size > 10_000
    assert (tmp_path / "cmp" / "periodic_profile.png").stat().st_size > 10_000
    assert not (tmp_path / "cmp" / "gs.png").exists()


# --- post: clusters across the seam, the drive's log ------------------------------------------

def test_a_cluster_across_the_seam_is_one():
    eps = np.ones((20, 4))
    eps[0:2, 1:3] = 0.7
    eps[18:20, 1:3] = 0.7
    periodic_found = post.find_clusters(eps, 1e-4, 1e-4, periodic=True)
    assert len(periodic_found) == 1
    assert periodic_found[0]["cells"] == 8 and periodic_found[0]["height"] == pytest.approx(4e-4)
    assert periodic_found[0]["y_centroid"] == pytest.approx(0.0, abs=1e-12) or \
        periodic_found[0]["y_centroid"] == pytest.approx(20e-4, abs=1e-12)
    assert len(post.find_clusters(eps, 1e-4, 1e-4)) == 2


def test_the_drive_series_and_its_settling(tmp_path):
    """From pcddFoam's table of gas steps and, for a run made before it,
    from its log's per-step lines: the same series, a repeated step (a
    continued run) the later row's."""
    supers = [1.0, 1.69, 1.7001, 1.6999, 1.7]
    header = "time,pressure_drop,inlet,outlet,imbalance,mapping_source,courant_max," + ",".join(periodic.DRIVE_COLUMNS)
    table, lines = [header], []
    for n, sup in enumerate(supers, start=1):
        table.append(f"{n * 2e-6!r},5.0,1e-7,1e-7,0,0,0.1,{sup!r},1.7,1.6,1.7,{-1000.0 * n!r},-1e-07")
        lines += [f"Time = {n * 2e-6:g}", "", "massBalance: inlet = 1e-07 outlet = 1e-07 dVgas/dt = 0 imbalance = 0 "
                  "mappingSource = 0 sumLocalError = 0 [m3/s] pressureDrop = 5.0 [Pa]",
                  f"meanFlowDrive: superficial = {sup!r} cells = 1.7 predicted = 1.6 target = 1.7 [m/s] "
                  f"dpdy = {-1000.0 * n!r} [Pa/m] wallForceOnGas = -1e-07 [N]"]
    # a continued run repeats the last step: the later row wins
    table.append(f"{5 * 2e-6!r},5.0,1e-7,1e-7,0,0,0.1,1.7,1.7,1.7,1.7,-7.0,-1e-07")
    lines += ["Time = 1e-05", "massBalance: inlet = 1e-07 outlet = 1e-07 dVgas/dt = 0 imbalance = 0 mappingSource = 0 "
              "sumLocalError = 0 [m3/s] pressureDrop = 5.0 [Pa]",
              "meanFlowDrive: superficial = 1.7 cells = 1.7 predicted = 1.7 target = 1.7 [m/s] "
              "dpdy = -7.0 [Pa/m] wallForceOnGas = -1e-07 [N]"]
    new, old = tmp_path / "new", tmp_path / "old"
    (new / "postProcessing").mkdir(parents=True)
    (new / "postProcessing" / "gasSteps.csv").write_text("\n".join(table) + "\n")
    old.mkdir()
    (old / "log.pcddFoam").write_text("\n".join(lines) + "\n")
    for folder in (new, old):
        drive = periodic.drive_series(folder)
        np.testing.assert_allclose(drive["time"], [2e-6, 4e-6, 6e-6, 8e-6, 1e-5])
        assert drive["dpdy"][-1] == -7.0
        assert periodic.settling_steps(drive["superficial"], drive["target"]) == 2
    assert periodic.settling_steps([1.0, 1.0], [1.7, 1.7]) is None
