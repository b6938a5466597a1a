"""What a user meets when an input is wrong: exit status 2, one line naming
the file (and the line of a TOML error) or the option, no traceback, and
nothing written, so that the corrected command runs. And a local batch
stopped by Ctrl-C: its running run stops with a checkpoint, the batch
says how to go on, and going on resumes the run."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from liggfoam.base import paths
from liggfoam.inputs.case import RunCase

CLI = [sys.executable, "-m", "liggfoam.cli"]
ENV = dict(os.environ, PYTHONPATH=str(paths.ROOT / "scripts"))


def _call(*args, timeout=300):
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout, env=ENV)


def _smoke_with(tmp_path: Path, text: str) -> Path:
    """The smoke case with `text` in place of its case.toml's lines of the same keys."""
    case = tmp_path / "case"
    shutil.copytree(paths.CASES / "smoke", case)
    keys = {line.split("=")[0].strip() for line in text.splitlines() if "=" in line}
    kept = [line for line in (case / "case.toml").read_text().splitlines()
            if line.split("=")[0].strip() not in keys]
    (case / "case.toml").write_text("\n".join(kept + text.splitlines()) + "\n")
    return case


BAD_CASES = [
    # (case.toml lines, command-line options, what the message says)
    ("nx = 4\nnx = 5", [], "not valid TOML: Cannot overwrite a value (at line"),
    ("nx = true", [], "nx: must be a whole number >= 1, got True"),
    ("width = true", [], "width: must be a positive number, got True"),
    ("end_time = 1e-12", [], "end_time: 1e-12 s is shorter than one CFD step"),
    ("width = 5e-5", [], "width: 5e-05 m is not wider than a particle"),
    ("feed_zone_height = 0.5", [], "feed_zone_height: 0.5 m is above the riser's top"),
    ("inlet_velocty = 3.0", [], "inlet_velocty: unknown key; did you mean inlet_velocity?"),
    ("", ["--end-time", "0"], "end_time: must be a positive number, got 0.0 (from the command line)"),
    ("", ["--set", "seed=0"], "seed: must be a whole number >= 1, got 0 (from the command line)"),
    ("", ["--set", "inlet_velocty=2"], "inlet_velocty: unknown key (from the command line); did you mean"),
]


@pytest.mark.parametrize("text, options, message", BAD_CASES, ids=[m.split(":")[0] for _, _, m in BAD_CASES])
def test_a_bad_case_exits_2_naming_the_file_and_writes_nothing(tmp_path, text, options, message):
    case = _smoke_with(tmp_path, text)
    out = tmp_path / "runs" / "x"
    result = _call("run", case, "--out", out, *options)
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.startswith(f"liggfoam: error: {case / 'case.toml'}: ") and message in result.stderr, \
        result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "runs").exists()


def test_a_case_file_that_is_not_text_is_one_line(tmp_path):
    case = tmp_path / "case"
    case.mkdir()
    (case / "case.toml").write_bytes(b"nx = 4\n\xff\xfe\n")
    result = _call("run", case, "--out", tmp_path / "out")
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1, result.stderr
    assert f"{case / 'case.toml'}: cannot be read" in result.stderr
    assert not (tmp_path / "out").exists()


@pytest.fixture
def read_only_folder(tmp_path):
    where = tmp_path / "ro"
    where.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(where)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    yield where
    subprocess.run(["umount", str(where)], check=True)


def test_an_out_folder_one_cannot_write_in_is_one_line(read_only_folder):
    result = _call("run", paths.CASES / "smoke", "--out", read_only_folder / "run")
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.strip() == (f"liggfoam: error: {read_only_folder / 'run'}: {read_only_folder} "
                                     "is on a read-only file system")


def test_post_of_a_run_one_cannot_write_in_names_out_and_out_works(tmp_path):
    run_dir = tmp_path / "run"
    done = _call("run", paths.CASES / "smoke", "--out", run_dir)
    assert done.returncode == 0, done.stdout + done.stderr
    shutil.rmtree(run_dir / "vtk", ignore_errors=True)  # (text outputs: the VTK files post would convert)
    frozen = tmp_path / "frozen"
    frozen.mkdir()
    subprocess.run(["mount", "--bind", "-o", "ro", str(run_dir), str(frozen)], check=True)
    try:
        subprocess.run(["mount", "-o", "remount,ro,bind", str(frozen)], check=True)
        refused = _call("post", frozen)
        assert refused.returncode == 2 and "Traceback" not in refused.stderr, refused.stderr
        assert "read-only file system (--out writes elsewhere)" in refused.stderr
        elsewhere = _call("post", frozen, "--out", tmp_path / "post")
        assert elsewhere.returncode == 0, elsewhere.stdout + elsewhere.stderr
        assert (tmp_path / "post" / "summary.json").is_file() and (tmp_path / "post" / "gs.csv").is_file()
        report = _call("report", frozen, "--out", tmp_path / "report")
        assert report.returncode == 0, report.stdout + report.stderr
        assert (tmp_path / "report" / "report.html").is_file()
        assert (tmp_path / "report" / "post" / "gs.png").stat().st_size > 1000
    finally:
        subprocess.run(["umount", str(frozen)], check=True)
    assert not (run_dir / "post").exists()


def test_keys_lists_every_case_key_with_its_unit_and_default():
    from dataclasses import fields
    result = _call("keys")
    assert result.returncode == 0
    lines = result.stdout.splitlines()
    assert lines[0].split() == ["key", "goes", "to", "unit", "default", "takes", "meaning"]
    table = lines[1:lines.index("")]
    listed = {line.split()[0]: line.split()[1:4] for line in table}
    assert list(listed) == [f.name for f in fields(RunCase)]
    assert listed["width"] == ["dem+gas", "m", "0.0025"] and listed["hamaker"] == ["dem", "J", "1e-20"]
    assert listed["drag_law"] == ["dem", "-", "'study'"] and listed["dense_eps"] == ["post", "-", "0.85"]
    assert all(f.metadata["meaning"] and f.metadata["unit"] for f in fields(RunCase))
    takes = lines[0].index("takes")  # the column of each key's values (the rule's phrase)
    rows = {line.split()[0]: line for line in table}
    assert rows["width"][takes:].startswith("a positive number ")
    assert rows["coupling_weights"][takes:].startswith("one of cell, bilinear ")
    # then the drag family: every law, porosity, correction with its parameters, older name
    from liggfoam.models import drag
    family = result.stdout.split("drag choices", 1)[1]
    for name in [*drag.LAWS, *drag.POROSITIES, *drag.CORRECTIONS, *drag.ALIASES]:
        assert f"\n    {name} " in family, name
    assert "filter_size [m]" in family and "from drag_filter_size" in family


def test_info_says_what_a_run_folder_holds_and_the_default_folder_is_under_the_current_one(tmp_path):
    done = subprocess.run([*CLI, "run", str(paths.CASES / "smoke"), "--set", "checkpoint_every=0.001"],
                          capture_output=True, text=True, timeout=300, env=ENV, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    run_dir = tmp_path / "runs" / "smoke"
    info = _call("info", run_dir)
    assert info.returncode == 0, info.stderr
    lines = info.stdout.splitlines()
    assert lines[0] == f"run {run_dir} (case smoke): complete"
    assert lines[1].startswith("simulated time 0.002 of 0.002 s, wall time ")
    assert "checkpoint_every = 0.001" in lines[2] and "n_particles = 200" in lines[2]
    assert lines[3] == "newest checkpoint: DEM step 8000 (t = 0.002 s)" and len(lines) == 4
    (run_dir / "summary.json").unlink()  # as a kill leaves it
    unfinished = _call("info", run_dir).stdout.splitlines()
    assert unfinished[0].endswith(": unfinished (no summary: killed, or not started)")
    assert unfinished[-1] == f"continue with: liggfoam run --resume {run_dir}"
    assert _call("info", tmp_path).returncode == 2


def test_cells_smaller_than_three_particles_are_warned_of():
    assert RunCase().warnings() == []
    (warning,) = RunCase(nx=40).warnings()  # 62.5 um cells, 1.2 particle diameters
    assert warning.startswith("nx, ny: cells of 0.0625 x 0.25 mm are 1.2 particle diameters across")


def test_ctrl_c_stops_a_local_batch_cleanly_and_a_rerun_goes_on(tmp_path):
    sweep = tmp_path / "sweep.toml"
    # the first run long enough (about 15 s on a quiet machine) that the
    # Ctrl-C lands while it goes; the second short: it only has to run
    sweep.write_text(f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[set]\nend_time = 0.04\n'
                     "checkpoint_every = 0.001\n[variants.first]\nseed = 1\n[variants.second]\nseed = 2\n"
                     "end_time = 0.004\n")
    run_dir = tmp_path / "runs" / "first"
    batch = subprocess.Popen([*CLI, "batch", str(sweep)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=ENV, start_new_session=True)
    deadline = time.monotonic() + 120
    while not list((run_dir / "checkpoints").glob("ckpt-*.json")):
        assert time.monotonic() < deadline and batch.poll() is None, "no checkpoint"
        time.sleep(0.2)
    os.killpg(batch.pid, signal.SIGINT)  # what Ctrl-C at the terminal sends
    out, err = batch.communicate(timeout=180)
    assert batch.returncode == 1, out + err
    assert "Traceback" not in err
    assert f"continue with: liggfoam batch {sweep}" in out and "1 not started" in out, out
    with open(tmp_path / "runs" / "batch_summary.csv") as f:
        rows = {row["run"]: row["status"] for row in csv.DictReader(f)}
    assert rows == {"first": "stopped", "second": "not started"}
    again = _call("batch", sweep, timeout=600)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "resumed from its newest checkpoint" in (tmp_path / "runs" / "logs" / "first.log").read_text()
    with open(tmp_path / "runs" / "batch_summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["complete", "complete"]
    first_wall = float(rows[0]["wall_s"])
    legs = [float(json.loads(p.read_text())["timings_s"]["wall"])
            for p in [run_dir / "summary.json", *run_dir.glob("superseded-*/summary.json")]]
    assert len(legs) == 2 and first_wall == pytest.approx(sum(legs), rel=1e-5)
