"""Disk space: a run is refused before it starts when the disk
has no room for its estimated output, and stopped cleanly (both codes, the
summary written, nothing lost) when the disk fills while it goes. On small
tmpfs file systems of their own."""

from __future__ import annotations

import json
import subprocess
import threading
import time

import pytest

from liggfoam.runs import checkpoints, disk_space, run_outputs
from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.runs.launch import run

from conftest import processes_of

SMOKE = paths.CASES / "smoke"


@pytest.fixture
def small_disk(tmp_path):
    """A tmpfs of a given size (MB), unmounted after the test."""
    mounted = []

    def make(megabytes):
        where = tmp_path / f"disk{len(mounted)}"
        where.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={megabytes}m", "tmpfs", str(where)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
        mounted.append(where)
        return where
    yield make
    for where in mounted:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


def test_the_estimate_covers_what_a_run_writes(tmp_path):
    """The smoke run's estimate against what it wrote: within a factor 1.5
    either way (the margin of the check is 1.2 plus the reserve)."""
    case = load_case(SMOKE)
    summary = run(case, tmp_path / "run", echo=lambda *a, **k: None)
    assert summary["status"] == "complete"
    written = sum(f.stat().st_size for f in (tmp_path / "run").rglob("*") if f.is_file())
    estimate = disk_space.expected_output(case)["total"]
    print(f"\n  smoke: estimate {estimate / 2**20:.2f} MB, written {written / 2**20:.2f} MB")
    assert estimate / 1.5 < written < estimate * 1.5


def test_a_run_without_room_is_refused_before_it_starts(small_disk):
    disk = small_disk(2)
    out = disk / "run"
    result = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "run", str(SMOKE), "--out", str(out)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "not enough free space" in result.stderr and "MB are free" in result.stderr
    assert not out.exists()  # nothing was made


def test_a_disk_that_fills_stops_the_run_cleanly(small_disk):
    disk = small_disk(60)
    case = load_case(SMOKE, {"end_time": 0.03})
    out = disk / "run"
    box = {}
    t = threading.Thread(target=lambda: box.update(summary=run(case, out, echo=lambda *a, **k: None)))
    t.start()
    log = out / "dem" / "log.liggghts"
    deadline = time.monotonic() + 60
    while not (log.exists() and len(run_outputs.thermo_table(log.read_text(errors="replace")).get("step", [])) >= 2):
        assert time.monotonic() < deadline and t.is_alive()
        time.sleep(0.2)
    # Something else fills the disk to 4 MB below full.
    free = disk_space.free_bytes(disk)
    with open(disk / "ballast", "wb") as f:
        f.truncate(0)
        f.write(b"\0" * (free - 4 * disk_space.MB))
    t.join(60)
    assert not t.is_alive()
    summary = box["summary"]
    # A clean stop with a checkpoint in the room the held file kept.
    assert summary["status"] == "stopped", summary.get("messages")
    assert "below the" in summary["stop_reason"] and "reserve" in summary["stop_reason"]
    assert json.loads((out / "summary.json").read_text())["status"] == "stopped"
    assert summary["newest_checkpoint"]["dem_step"] == summary["final"]["step"]
    assert checkpoints.problems(out, out / "checkpoints" / f"ckpt-{summary['final']['step']}.json") == []
    assert not processes_of(out)
    # What was written is kept: the snapshots so far, readable.
    snaps = run_outputs.complete_snapshots(out)
    assert snaps and all(len(run_outputs.read_particles(path, 1.0)["id"]) == 200 for _, path in snaps)
