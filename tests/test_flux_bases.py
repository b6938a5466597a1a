"""G_s on its two bases (physics.md 4) in a coupled smoke run: per slab area
as fix riser/feed counts it, and on the 3D-equivalent basis that post
computes from the removal record (each leaving particle's mass times the
pseudo-2D weight of the gas porosity at it).

The independent recomputation: for every particle that left at DEM step m,
its cell at the exchange before (step I floor((m - 1) / I), the particle's
place in that exchange's dump), the gas's eps_3D and eps_2D of that cell in
the time folder of the CFD step solved at that exchange, the weight
(1 - eps_3D) / ((2/3)(1 - eps_2D)) straight from physics.md 3.2b, summed per
flux window: equal to post's G_s_3d to 1e-9. The slab basis recomputed from
the same record equals fix riser/feed's windows to 1e-12."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.runs import run_outputs

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"


@pytest.fixture(scope="module")
def every_exchange_run(tmp_path_factory):
    """The smoke case to 1.5 ms with the gas written at every CFD step and the
    particles at every exchange."""
    out = tmp_path_factory.mktemp("flux") / "smoke"
    run = subprocess.run([str(LIGGFOAM), "run", str(paths.CASES / "smoke"), "--out", str(out),
                          "--set", "end_time=1.5e-3", "--set", "cfd_write_every=1", "--set", "dump_every=8"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    post = subprocess.run([str(LIGGFOAM), "post", str(out)], capture_output=True, text=True, timeout=300)
    assert post.returncode == 0, post.stdout + post.stderr
    return out


def test_3d_equivalent_flux_equals_an_independent_recomputation(every_exchange_run):
    run = every_exchange_run
    case = run_outputs.load_inputs(run)
    interval, dx, dy = case.interval, case.width / case.nx, case.height / case.ny
    removed = run_outputs.removal_series(run)
    assert len(removed["time"]) > 20, "the smoke run should carry particles out"
    snapshots = dict(run_outputs.complete_snapshots(run))
    folders = {round(t / case.cfd_dt): folder for t, folder in run_outputs.complete_field_times(run)}
    weights = []
    for step, pid in zip(removed["step"].astype(int), removed["id"].astype(int)):
        exchange = (step - 1) // interval
        particles = run_outputs.read_particles(snapshots[exchange * interval], case.dem_dt)
        at = np.flatnonzero(particles["id"] == pid)[0]
        i = min(int(particles["x"][at] / dx), case.nx - 1)
        j = min(int(particles["y"][at] / dy), case.ny - 1)
        cells = run_outputs.read_cells(folders[exchange + 1], case.nx, case.ny)
        eps3, eps2 = cells.eps[j, i], cells.eps2d[j, i]
        weights.append((1.0 - eps3) / (2.0 / 3.0 * (1.0 - eps2)))
    weights = np.array(weights)
    gs = run_outputs.read_columns(run / "post" / "gs.csv")
    flux = run_outputs.flux_series(run)
    area = case.width * case.diameter
    start, end = gs["window_start_s"], gs["window_end_s"]
    slab, equivalent = np.zeros(len(end)), np.zeros(len(end))
    for t, m, w in zip(removed["time"], removed["mass"], weights):
        k = np.flatnonzero((start < t) & (t <= end * (1 + 1e-12)))
        if k.size:
            slab[k[0]] += m
            equivalent[k[0]] += m * w
    length = end - start
    np.testing.assert_allclose(slab / (length * area), flux["G_s"], rtol=1e-12)
    np.testing.assert_allclose(equivalent / (length * area), gs["G_s_3d_kg_m2s"], rtol=1e-9)
    # the weight is not 1: the 3D bed carries less solid than the slab in dilute cells
    assert 0.1 < np.mean(weights) < 0.9


def test_summary_states_both_bases(every_exchange_run):
    import json
    g = json.loads((every_exchange_run / "post" / "summary.json").read_text())["G_s"]
    assert g["mean_3d"] < g["mean"]
    assert g["ratio_3d_to_correlation"] == pytest.approx(g["mean_3d"] / g["correlation_G_s_star"], rel=1e-12)


def test_force_budget_closes_the_solids_momentum_balance(every_exchange_run):
    """The budget's time-mean whole force on the riser's solids (LIGGGHTS's
    fy at every exchange's snapshot over the statistics interval) against
    their momentum balance over the same interval from velocities alone:
    (P(t2) - P(t1) + the momentum of the particles that left) / (t2 - t1),
    fed particles coming in at rest: within 1 % (measured 0.02 %). Its terms add up to the
    whole force exactly (the remainder is contacts, walls and vdW), and the
    drag and pressure force are those of the snapshots' columns."""
    import json
    run = every_exchange_run
    case = run_outputs.load_inputs(run)
    summary = json.loads((run / "post" / "summary.json").read_text())
    budget, t_from = summary["force_budget"], summary["averaging"]["from"]
    snaps = [(s, p) for s, p in run_outputs.complete_snapshots(run) if s * case.dem_dt >= t_from - 1e-12]
    assert budget["snapshots"] == len(snaps) > 50
    first, last = (run_outputs.read_particles(p, case.dem_dt) for p in (snaps[0][1], snaps[-1][1]))
    mass = case.density * 4 / 3 * np.pi * case.diameter**3 / 8
    t1, t2 = first.time, last.time
    removed = run_outputs.removal_series(run)
    out = (removed["time"] > t1) & (removed["time"] <= t2)
    rate = (mass * (last["vy"].sum() - first["vy"].sum()) + np.sum(removed["mass"][out] * removed["vy"][out])) / (t2 - t1)
    total = budget["total_N"]
    assert total["net"] == pytest.approx(rate, rel=0.01), (total, rate)  # measured 0.02 %
    parts = total["drag"] + total["pressure"] + total["contacts_walls_vdw"] + total["weight"]
    assert parts == pytest.approx(total["net"], rel=1e-9)
    # the riser's solids are carried up: the drag several times their weight
    assert total["drag"] > 5 * -total["weight"] > 0
