"""The particles at the side walls and their gas (physics.md 3.3): a bed at
the study's loading (8230 particles in 2.5 x 40 mm, here 2058 in a
2.5 x 10 mm riser with the same grid spacing), u0 = 1.7 m/s, the feed
holding the count, 10 ms coupled. Independent values: the single-phase
flow of the same riser (gas alone, the same 10 ms), whose wall cells are
slower than its core (no-slip), and the bed's mean particle density.

With the default consistent weights (`cell`: a particle's gas and its
reaction in the same cell) the wall-cell gas stays no faster than the core
(time mean over 5-10 ms of wall/core <= 1, the single-phase profile giving
less than 1) and the particles within 90 um of a wall stay at no less than
0.85 of the mean density (they may gather there: wall strands). The
toolkit's older scheme, retired since (the gas towards zero at the walls,
the reaction whole into the cell), failed both: its wall cells' gas lost
part of its particle sink, ran ahead of the core and thinned the walls
(docs/physics.md)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.runs import run_outputs
from liggfoam.inputs.case import load_case
from liggfoam.inputs.foam_case import gas_case_of, mesh_case, run_gas_solver, write_case
from liggfoam.base.foam_io import time_folders
from liggfoam.runs.launch import run

BAND = 90e-6     # m from a wall: the centres of the particles nearest it
LATE = 5e-3      # s: the averages are over 5-10 ms


def _quiet(*_args, **_kw):
    pass


def _riser(scheme: str):
    base = load_case(paths.CASES / "case1")
    return replace(base, name=f"wall_{scheme}", height=1e-2, ny=40, n_particles=2058, end_time=0.01,
                   dump_every=2000, cfd_write_every=250, probe_every=0, thermo_every=4000,
                   flux_window=0.0025, coupling_weights=scheme)


def _wall_over_core_gas(cfd_dir, nx, ny):
    """Time mean over t >= LATE of the wall cells' mean Uy over the central
    cells' (rows of the middle 70 % of the height)."""
    ratios = []
    for time, folder in time_folders(cfd_dir):
        if time < LATE - 1e-9:
            continue
        uy = run_outputs.read_cells(folder, nx, ny).u[int(0.15 * ny):int(0.85 * ny), :, 1].mean(axis=0)
        ratios.append(0.5 * (uy[0] + uy[-1]) / uy[nx // 2 - 2:nx // 2 + 2].mean())
    assert len(ratios) >= 10
    return float(np.mean(ratios))


def _wall_density(run_dir, case):
    """Time mean over t >= LATE of the number density of particle centres
    within BAND of a side wall over the mean density (the centres can come
    no nearer than a radius; the bottom millimetre, where the feed is, left
    out)."""
    r = case.diameter / 2
    ratios = []
    for step, path in run_outputs.complete_snapshots(run_dir):
        if step * case.dem_dt < LATE - 1e-12:
            continue
        p = run_outputs.read_particles(path, 1.0)
        x = p["x"][p["y"] > 1e-3]
        near = (x < BAND) | (x > case.width - BAND)
        ratios.append((near.sum() / (2 * (BAND - r))) / (x.size / (case.width - 2 * r)))
    assert len(ratios) >= 10
    return float(np.mean(ratios))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("walls")
    summaries = {"cell": run(_riser("cell"), folder / "cell", echo=_quiet)}
    out = {}
    for scheme, summary in summaries.items():
        assert summary["status"] == "complete", summary.get("messages")
        case = _riser(scheme)
        out[scheme] = {"gas": _wall_over_core_gas(folder / scheme / "cfd", case.nx, case.ny),
                       "density": _wall_density(folder / scheme, case),
                       "particles": summary["final"]["particles"]}
    # The gas alone in the same riser, the same time.
    gas = gas_case_of(_riser("cell"))
    gas = replace(gas, end_time=0.01, cfd_write_every=250)
    case_dir = write_case(folder / "single_phase", gas)
    mesh_case(case_dir)
    run_gas_solver(case_dir)
    out["single phase"] = {"gas": _wall_over_core_gas(case_dir, gas.nx, gas.ny)}
    return out


def test_single_phase_wall_cells_are_slower_than_the_core(runs):
    assert runs["single phase"]["gas"] < 1.0, runs


def test_consistent_weights_keep_the_walls(runs):
    cell = runs["cell"]
    assert cell["particles"] == 2058
    assert cell["gas"] <= 1.0, f"wall-cell gas {cell['gas']:.3f} of the core's ({runs})"
    assert cell["density"] >= 0.85, f"near-wall density {cell['density']:.3f} of the mean ({runs})"
