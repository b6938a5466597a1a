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
    """Both states (the initial one, and the riser in full flow the bench
    makes itself, here after 10 exchanges), every variant of each, ratios
    and the targets with their values, limits and whether they are met."""
    result = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "bench", "--steps", "16",
                             "--repeats", "1", "--scaling-steps", "8", "--state-time", "2e-5", "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout + result.stderr
    data = json.loads((tmp_path / "results.json").read_text())
    assert set(data["states"]) == {"initial", "full_flow"}
    assert data["full_flow_state"]["time_s"] == pytest.approx(2e-5) and data["full_flow_state"]["particles"] == 8230
    assert (tmp_path / "full_flow_state" / "summary.json").is_file()
    for state, results in data["states"].items():
        expected = {"stock_liggghts", "liggghts_pcdd", "pcddfoam", "coupled", "coupled_overlapped"}
        assert set(results["variants"]) == expected | ({"dpmfoam"} if state == "initial" else set()), state
        for v in results["variants"].values():
            assert v["seconds"] > 0 and len(v["runs"]) == 1
            assert v["particle_steps_per_second_per_core"] == pytest.approx(8230 * 16 / (v["seconds"] * v["cores"]))
        assert {"liggghts_pcdd / stock_liggghts", "coupled_overlapped / liggghts_pcdd",
                "coupled_overlapped / stock_liggghts"} <= set(results["ratios"])
        # The DEM profile has every part, none negative, and does not claim more
        # than the loop (its timers nest within it; a factor 1.5 leaves room for
        # the rounding of LIGGGHTS's own breakdown on a busy machine). How well
        # they add up is the benchmark's output, not a test: timings are noisy.
        for name in ("coupled", "coupled_overlapped"):
            parts = results["dem_profile"][name]
            assert {"liggghts pair forces", "fix pcdd/drag neighbourhood", "fix pcdd/drag drag",
                    "coupling: waiting for the CFD side", "stock fixes and integration"} <= set(parts), parts
            assert all(v >= 0 for v in parts.values()), parts
            assert sum(parts.values()) <= 1.5 * results["variants"][name]["seconds"] + 0.05, parts
        assert 0 <= results["exchange"]["share_of_wall"] < 1
    # Each target is reported with its value and whether it is met (not asserted: timings).
    from liggfoam.bench.suite import TARGETS
    assert [(t["state"], t["name"]) for t in data["targets"]] == [(state, name) for state, name, _, _ in TARGETS]
    for target in data["targets"]:
        at_most = target["at_most"]
        assert target["met"] == (target["value"] <= target["limit"] if at_most else target["value"] >= target["limit"])
    assert "| coupled |" in (tmp_path / "results.md").read_text()
    scale = data["scaling"]
    assert [(r["particles"], r["ranks"]) for r in scale["rows"]] == [(n, k) for n in (2058, 8230, 32920) for k in (1, 2)]
    assert 0.0 < scale["exponent_time_vs_particles"] < 3.0
    bad = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "bench", "--steps", "12"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "multiple of 8" in bad.stderr


def test_the_full_flow_input_starts_the_particles_of_the_state(tmp_path):
    """The DEM variants' input from a state (bench/dem_steps.dem_input with
    state=...) puts each particle at its place with its velocity: the
    dump of step 0 holds them (ids in the state's order)."""
    import numpy as np

    from liggfoam.bench.dem_steps import dem_input
    from liggfoam.inputs.liggghts_pieces import Material
    from liggghts_runs import dump_per_atom, run_liggghts

    rng = np.random.default_rng(3)
    x = np.array([0.5e-3, 1.2e-3, 2.0e-3, 0.8e-3])
    y = np.array([1e-3, 10e-3, 20e-3, 35e-3])
    vx, vy = rng.uniform(-0.1, 0.1, 4), rng.uniform(0.5, 1.9, 4)
    script = dem_input(False, False, 0, Material(), state=(x, y, vx, vy))
    script = script.replace("run             0", "dump            d all custom 1 state.txt id x y vx vy\nrun             0")
    run_liggghts(tmp_path, script)
    rows = dump_per_atom(tmp_path, "state.txt")
    np.testing.assert_array_equal(rows[:, 0], [1, 2, 3, 4])
    for column, want in zip(range(1, 5), (x, y, vx, vy)):
        np.testing.assert_allclose(rows[:, column], want, rtol=1e-5)  # the dump's six digits


def test_a_branch_is_timed_by_its_own_leg(tmp_path):
    """A branched run's DEM log holds its parent's legs before its own (and
    its summary sums them); the bench times the branch by its own leg: the
    loop time and fix timings after the log's last read_restart."""
    from liggfoam.bench.full_flow import own_leg_timings

    def leg(loop, drag):
        return (f"read_restart    checkpoints/dem.80.restart\nfix pcdd/drag timing: neighbourhood 1.5 s (10 calls), "
                f"drag {drag} s (80 calls)\nLoop time of {loop} on 1 procs for 80 steps with 10 atoms\n\n"
                "Pair  time (%) = 0.25 (10)\n")
    (tmp_path / "dem").mkdir()
    (tmp_path / "cfd").mkdir()
    (tmp_path / "dem" / "log.liggghts").write_text("LIGGGHTS (Version 3.8.0)\n"
                                                   + leg(130.5, 20.0).replace("read_restart    checkpoints/dem.80"
                                                                              ".restart\n", "") + leg(2.25, 0.75))
    (tmp_path / "cfd" / "log.pcddFoam").write_text("pcddFoam timing: receive 0.5 s, gas solve 0.25 s (250 steps)\n")
    timings = own_leg_timings(tmp_path, {"dem_loop": 132.75, "dem_packing": 0.1, "phases": {}})
    assert timings["dem_loop"] == 2.25 and timings["dem_packing"] == 0.1
    assert timings["phases"]["dem"] == {"pcdd/drag neighbourhood": 1.5, "pcdd/drag drag": 0.75,
                                        "liggghts pair forces": 0.25}
    assert timings["phases"]["cfd"] == {"receive": 0.5, "gas solve": 0.25}
