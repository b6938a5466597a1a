"""The benchmark machinery (liggfoam bench): frame sizes from the protocol's
layout, and a tiny side-by-side run that writes every result (the timings
themselves are reported, not asserted: the machine is shared)."""

from __future__ import annotations

import json
import subprocess

import pytest

from liggfoam.base import paths
from liggfoam.bench.suite import exchange_bytes


@pytest.mark.parametrize("n", [1, 200, 8230])
def test_bytes_per_exchange_follow_the_frame_layout(n):
    # PROTOCOL.md: 48-byte header; per field 16 bytes + name padded to 8 + 8 bytes a value.
    dem = 48 + (16 + 8 + 8 * n) + 3 * (16 + 8 + 24 * n) + (16 + 8 + 8 * n)  # id; x, v, force; radius
    cfd = 48 + (16 + 8 + 8 * n) + 2 * (16 + 8 + 24 * n) + (16 + 8 + 8 * n) + (16 + 16 + 8 * 1600)
    assert exchange_bytes(n, 10, 160) == {"dem_to_cfd": dem, "cfd_to_dem": cfd}


def test_tiny_benchmark_writes_its_results(tmp_path):
    result = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "bench", "--steps", "16",
                             "--repeats", "1", "--scaling-steps", "8", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    data = json.loads((tmp_path / "results.json").read_text())
    assert set(data["variants"]) == {"stock_liggghts", "liggghts_pcdd", "pcddfoam", "coupled", "coupled_overlapped",
                                     "dpmfoam"}
    for v in data["variants"].values():
        assert v["seconds"] > 0 and len(v["runs"]) == 1
        assert v["particle_steps_per_second_per_core"] == pytest.approx(8230 * 16 / (v["seconds"] * v["cores"]))
    assert set(data["ratios"]) == {"coupled / stock_liggghts", "coupled / (liggghts_pcdd + pcddfoam)",
                                   "coupled_overlapped / liggghts_pcdd", "coupled_overlapped / coupled",
                                   "coupled / dpmfoam", "coupled_overlapped / dpmfoam"}
    # Each target is reported with its value and whether it is met (not asserted: timings).
    from liggfoam.bench.suite import TARGETS
    assert [t["name"] for t in data["targets"]] == [name for name, _, _ in TARGETS]
    for target in data["targets"]:
        at_most = target["at_most"]
        assert target["met"] == (target["value"] <= target["limit"] if at_most else target["value"] >= target["limit"])
    # The DEM profile has every part, none negative, and does not claim more
    # than the loop (its timers nest within it; a factor 1.5 leaves room for
    # the rounding of LIGGGHTS's own breakdown on a busy machine). How well
    # they add up is the benchmark's output, not a test: timings are noisy.
    for name in ("coupled", "coupled_overlapped"):
        parts = data["dem_profile"][name]
        assert {"liggghts pair forces", "fix pcdd/drag neighbourhood", "fix pcdd/drag drag",
                "coupling: waiting for the CFD side", "stock fixes and integration"} <= set(parts), parts
        assert all(v >= 0 for v in parts.values()), parts
        assert sum(parts.values()) <= 1.5 * data["variants"][name]["seconds"] + 0.05, parts
    assert 0 <= data["exchange"]["share_of_wall"] < 1
    assert "| coupled |" in (tmp_path / "results.md").read_text()
    scale = data["scaling"]
    assert [(r["particles"], r["ranks"]) for r in scale["rows"]] == [(n, k) for n in (2058, 8230, 32920) for k in (1, 2)]
    assert 0.0 < scale["exponent_time_vs_particles"] < 3.0
    bad = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "bench", "--steps", "12"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "multiple of 8" in bad.stderr
