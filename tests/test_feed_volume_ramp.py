"""A fed or removed particle's volume comes into and goes out of the gas
smoothly (pcddFoam's volumeRampSteps), so the feed and the outlet make no
pressure pulses. Independent value: the same riser with the same particles
and no feed and no outlet (feed_mode closed: a top wall, nothing leaves,
nothing is fed), whose step-to-step fluctuations come from the particles'
motion alone. With the ramp the riser with feed and outlet fluctuates
within a factor 1.5 of that, in the outlet/inlet gas flux ratio and in the
step-to-step change of the pressure drop; a volume that appears or vanishes
within one step (volume_ramp_steps 0) gives several times more (the test
fails on that). The gas mass balance holds to 1e-8 of the inlet flux."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam import paths
from liggfoam.case import load_case
from liggfoam.foam_io import read_log_records
from liggfoam.launch import run

SMOKE = paths.CASES / "smoke"
FACTOR = 1.5
START_UP = 50  # CFD steps: the bed's start from rest (the same in all three)


def _quiet(*_args, **_kw):
    pass


def _fluctuations(run_dir):
    records = read_log_records(run_dir / "cfd" / "log.pcddFoam", "massBalance")
    assert len(records) == 1000
    inflow = np.array([r["inlet"] for r in records])
    assert max(abs(r["imbalance"]) for r in records) < 1e-8 * inflow.min()
    later = records[START_UP:]
    ratio = np.array([r["outlet"] / r["inlet"] for r in later])
    drop = np.array([r["pressureDrop"] for r in later])
    return {"flux ratio std": ratio.std(), "flux ratio swing": np.abs(ratio - 1).max(),
            "pressure drop step std": np.diff(drop).std()}


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ramp")
    out = {}
    for name, overrides in (("ramp", {}), ("closed", {"feed_mode": "closed"}),
                            ("at once", {"volume_ramp_steps": 0})):
        case = load_case(SMOKE, overrides)
        summary = run(case, folder / name.replace(" ", "_"), echo=_quiet)
        assert summary["status"] == "complete", summary.get("messages")
        out[name] = (summary, _fluctuations(folder / name.replace(" ", "_")))
    return out


def test_feed_and_outlet_fluctuate_no_more_than_a_closed_riser(smoke_runs):
    ramp_summary, ramp = smoke_runs["ramp"]
    closed_summary, closed = smoke_runs["closed"]
    assert ramp_summary["final"]["removed"] > 20, "particles crossed the outlet and were fed back"
    assert closed_summary["final"]["removed"] == 0 and closed_summary["final"]["fed"] == 0
    for key in ("flux ratio std", "pressure drop step std"):
        assert ramp[key] <= FACTOR * closed[key], f"{key}: {ramp[key]:.4g} with feed, {closed[key]:.4g} closed"


def test_a_volume_at_once_makes_pulses(smoke_runs):
    _, closed = smoke_runs["closed"]
    _, at_once = smoke_runs["at once"]
    assert at_once["flux ratio std"] > 2 * closed["flux ratio std"], (at_once, closed)
    assert at_once["pressure drop step std"] > 10 * closed["pressure drop step std"], (at_once, closed)
