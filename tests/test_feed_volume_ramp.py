"""The gas volume of the riser changes only by the solid coming in or going
out: a fed or removed particle's volume comes and goes smoothly (pcddFoam's
volumeRampSteps), and particles that only move make no net volume source
although the 2D-to-3D porosity mapping is not linear in the solid area
(continuityVolume conserving).

Independent values: (1) a closed riser (feed_mode closed: a top wall,
nothing fed, nothing leaves the riser) whose gas volume cannot change, so
its outlet flux equals the inlet's but for the solid area its discs press
across the top wall; with d(eps)/dt of the mapped porosity (mapped) the
outlet flux swings with the particles' motion by over ten times more.
(2) The same riser with feed and outlet fluctuates, step to step, within a
factor of that closed riser: 1.5 in the pressure drop, 5 in the
outlet/inlet flux ratio (the solid leaving through the outlet plane, a
disc's area per step, is a real volume flux that the closed riser has
not). A volume that appears or vanishes within one step
(volume_ramp_steps 0) gives several times more. The gas mass balance holds
to 1e-8 of the inlet flux."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.base.foam_io import read_gas_steps
from liggfoam.runs.launch import run

SMOKE = paths.CASES / "smoke"
PRESSURE_FACTOR = 1.5
FLUX_FACTOR = 5.0
START_UP = 50  # CFD steps: the bed's start from rest (the same in all runs)
RUNS = {
    "ramp": {},
    "closed": {"feed_mode": "closed"},
    "closed mapped": {"feed_mode": "closed", "continuity_volume": "mapped"},
    "at once": {"volume_ramp_steps": 0},
}


def _quiet(*_args, **_kw):
    pass


def _fluctuations(run_dir):
    steps = read_gas_steps(run_dir / "cfd")
    assert len(steps["time"]) == 1000
    inflow = steps["inlet"]
    assert np.abs(steps["imbalance"]).max() < 1e-8 * inflow.min()
    ratio = (steps["outlet"] / steps["inlet"])[START_UP:]
    drop = steps["pressure_drop"][START_UP:]
    return {"flux ratio std": ratio.std(), "flux ratio step std": np.diff(ratio).std(),
            "pressure drop step std": np.diff(drop).std(),
            "mapping source": np.abs(steps["mapping_source"] / steps["inlet"])[START_UP:].max()}


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ramp")
    out = {}
    for name, overrides in RUNS.items():
        case = load_case(SMOKE, overrides)
        summary = run(case, folder / name.replace(" ", "_"), echo=_quiet)
        assert summary["status"] == "complete", summary.get("messages")
        out[name] = (summary, _fluctuations(folder / name.replace(" ", "_")))
    return out


def test_moving_particles_make_no_gas_volume(smoke_runs):
    closed_summary, closed = smoke_runs["closed"]
    _, mapped = smoke_runs["closed mapped"]
    assert closed_summary["final"]["removed"] == 0 and closed_summary["final"]["fed"] == 0
    assert closed["mapping source"] > 0.01, "the mapping alone would make a volume source"
    assert closed["flux ratio std"] < 0.1 * mapped["flux ratio std"], (closed, mapped)


def test_feed_and_outlet_fluctuate_little_more_than_a_closed_riser(smoke_runs):
    ramp_summary, ramp = smoke_runs["ramp"]
    _, closed = smoke_runs["closed"]
    assert ramp_summary["final"]["removed"] > 20, "particles crossed the outlet and were fed back"
    assert ramp["pressure drop step std"] <= PRESSURE_FACTOR * closed["pressure drop step std"], (ramp, closed)
    assert ramp["flux ratio step std"] <= FLUX_FACTOR * closed["flux ratio step std"], (ramp, closed)


def test_a_volume_at_once_makes_pulses(smoke_runs):
    _, ramp = smoke_runs["ramp"]
    _, at_once = smoke_runs["at once"]
    assert at_once["flux ratio step std"] > 5 * ramp["flux ratio step std"], (at_once, ramp)
    assert at_once["pressure drop step std"] > 10 * ramp["pressure drop step std"], (at_once, ramp)
