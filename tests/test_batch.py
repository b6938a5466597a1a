"""Batches (liggfoam batch): a sweep of two smoke variants completes (two at
a time); run
again it skips both; killed (SIGKILL) during the second run and started
again, it leaves the first alone and completes only the second. Bad sweep
files are refused before anything runs. Named variants (one set of
values per run: a one-input-at-a-time sensitivity) run each with its own
values and fill a variant column of the table."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import time

import pytest

from liggfoam.base import paths

from conftest import processes_of

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"


def _sweep(tmp_path, end_time=1e-3, extra=""):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n{extra}\n[set]\nend_time = {end_time!r}\n'
                     "[vary]\ninlet_velocity = [2.5, 3.0]\n")
    return sweep


def _batch(sweep, *args, timeout=600):
    return subprocess.run([str(LIGGFOAM), "batch", str(sweep), *args], capture_output=True, text=True,
                          timeout=timeout)


def _fingerprint(folder):
    return {p.relative_to(folder): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_sweep_completes_then_skips(tmp_path):
    sweep = _sweep(tmp_path, extra="parallel = 2")  # both at once
    first = _batch(sweep)
    assert first.returncode == 0, first.stdout + first.stderr
    assert first.stdout.count("done ") == 2
    runs = tmp_path / "runs"
    with open(runs / "batch_summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["run"] for r in rows] == ["inlet_velocity=2.5", "inlet_velocity=3"]
    for row in rows:
        assert row["status"] == "complete"
        assert float(row["G_s_mean"]) >= 0 and 0 < float(row["eps_bar"]) < 1
    # the correlation grows with u0 (physics.md 4): 40.61 and 56.90 kg/(m2 s)
    assert [round(float(r["G_s_star"]), 2) for r in rows] == [40.61, 56.9]
    for png in ("gs_vs_u0.png", "eps_bar_vs_u0.png"):
        assert (runs / png).stat().st_size > 1000
    before = {name: _fingerprint(runs / name) for name in ("inlet_velocity=2.5", "inlet_velocity=3")}
    again = _batch(sweep)
    assert again.returncode == 0
    assert again.stdout.count("skip ") == 2 and "start " not in again.stdout
    assert {name: _fingerprint(runs / name) for name in before} == before


def test_killed_batch_resumes_with_the_unfinished_run(tmp_path):
    sweep = _sweep(tmp_path, end_time=6e-3)
    runs = tmp_path / "runs"
    proc = subprocess.Popen([str(LIGGFOAM), "batch", str(sweep)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    second_log = runs / "inlet_velocity=3" / "dem" / "log.liggghts"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        if second_log.is_file() and "Step" in second_log.read_text(errors="replace"):
            break
        assert proc.poll() is None, proc.stdout.read()
        time.sleep(0.2)
    else:
        pytest.fail("the second run did not start")
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    # the codes of the second run die with the batch (no orphans)
    deadline = time.monotonic() + 30
    while (left := processes_of(runs)) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not left, f"processes of the killed batch are still running: {left}"
    first = _fingerprint(runs / "inlet_velocity=2.5")
    listed = _batch(sweep, "--list")
    assert "inlet_velocity=2.5\tcomplete" in listed.stdout and "inlet_velocity=3\tincomplete" in listed.stdout
    again = _batch(sweep)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "skip inlet_velocity=2.5: complete" in again.stdout
    assert "start inlet_velocity=3 (resuming after an unfinished run)" in again.stdout
    assert again.stdout.count("done ") == 1
    assert _fingerprint(runs / "inlet_velocity=2.5") == first
    # The killed batch's launcher of that run got SIGTERM (it dies with its
    # parent) and stopped it cleanly with a checkpoint: the run goes on from
    # there, what it wrote after the checkpoint kept in superseded-1.
    summary = json.loads((runs / "inlet_velocity=3" / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["resumed"][0]["superseded"] == "superseded-1"
    assert (runs / "inlet_velocity=3" / "superseded-1" / "dem" / "log.liggghts").is_file()
    assert not (runs / "inlet_velocity=3.incomplete-1").exists()


@pytest.mark.parametrize("text, key", [
    ('base = "nowhere"\nout = "runs"\n', "nowhere"),
    ('out = "runs"\n', "base"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\nparalel = 2\n', "paralel"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[vary]\ninlet_velocity = []\n', "vary.inlet_velocity"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[vary]\nhamaker = [0.0, -1e-20]\n', "hamaker"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[set]\nend_tme = 1.0\n', "end_tme"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[variants.none]\nmirror = "nowhere"\n', "mirror"),
    (f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[variants]\nbad = 3\n', "variants.bad"),
])
def test_bad_sweep_files_are_refused_before_any_run(tmp_path, text, key):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(text)
    result = _batch(sweep, timeout=60)
    assert result.returncode == 2
    assert key in result.stderr
    assert not (tmp_path / "runs").exists()


def test_the_example_shell_script_drives_a_sweep(tmp_path):
    # scripts/examples/run_sweep.sh: lists, runs, then reads the batch table.
    sweep = _sweep(tmp_path)
    result = subprocess.run([str(paths.ROOT / "scripts" / "examples" / "run_sweep.sh"), str(sweep)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "inlet_velocity=2.5\tnew" in result.stdout and "inlet_velocity=3\tnew" in result.stdout
    assert result.stdout.count("done ") == 2
    assert "runs above the G_s* correlation:" in result.stdout
    assert (tmp_path / "runs" / "batch_summary.csv").is_file()


def test_named_variants_run_each_with_its_values(tmp_path):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'base = "{paths.CASES / "smoke"}"\nout = "runs"\n[set]\nend_time = 1e-3\n'
                     '[variants.no_vdw]\nhamaker = 0.0\n[variants.no_mirror]\nmirror = "none"\nseed = 2\n')
    listed = _batch(sweep, "--list", timeout=60)
    assert listed.returncode == 0, listed.stderr
    assert [line.split("\t")[0] for line in listed.stdout.splitlines()] == ["no_vdw", "no_mirror"]
    result = _batch(sweep)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    no_vdw = json.loads((tmp_path / "runs" / "no_vdw" / "inputs.json").read_text())
    no_mirror = json.loads((tmp_path / "runs" / "no_mirror" / "inputs.json").read_text())
    assert (no_vdw["hamaker"], no_vdw["mirror"], no_vdw["seed"]) == (0.0, "walls", 1)
    assert (no_mirror["hamaker"], no_mirror["mirror"], no_mirror["seed"]) == (1e-20, "none", 2)
    with open(tmp_path / "runs" / "batch_summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["run"], r["variant"], r["status"]) for r in rows] == [("no_vdw", "no_vdw", "complete"),
                                                                      ("no_mirror", "no_mirror", "complete")]
