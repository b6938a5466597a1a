"""Checkpoints of a coupled run: LIGGGHTS's restart file written
between runs at a checkpoint step and pcddFoam's time folder of the same
time, tied by a manifest of sizes and SHA-256; a checkpoint whose files no
longer match (cut short, changed) is ignored and the one before is used.
(Continuing a run from one: tests/test_resume.py.)"""

from __future__ import annotations

import json

import pytest

from liggfoam.runs import checkpoints
from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.runs.launch import run

SMOKE = paths.CASES / "smoke"


@pytest.fixture(scope="module")
def checkpointed_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ckpt") / "run"
    case = load_case(SMOKE, {"checkpoint_every": 5e-4})
    summary = run(case, out, echo=lambda *a, **k: None)
    assert summary["status"] == "complete", summary.get("messages")
    return out, case, summary


def test_each_checkpoint_pairs_the_dem_restart_with_the_gas_of_its_step(checkpointed_run):
    out, case, summary = checkpointed_run
    text = (out / "dem" / "in.liggghts").read_text()
    assert text.endswith("run             2000\nwrite_restart   checkpoints/dem.2000.restart\n"
                         "run             4000 upto\nwrite_restart   checkpoints/dem.4000.restart\n"
                         "run             6000 upto\nwrite_restart   checkpoints/dem.6000.restart\n"
                         "run             8000 upto\nwrite_restart   checkpoints/dem.8000.restart\n")
    assert checkpoints.restart_steps(out) == [2000, 4000, 6000, 8000]
    # Written between runs, before the exchange of the step: the gas of the same time.
    for step, time in ((2000, 250 * 2e-6), (4000, 500 * 2e-6), (6000, 750 * 2e-6), (8000, 2e-3)):
        body = json.loads((out / "checkpoints" / f"ckpt-{step}.json").read_text())
        assert body["dem_step"] == step and float(body["cfd_time"]) == pytest.approx(time, rel=1e-9)
        names = {p.rsplit("/", 1)[-1] for p in body["files"]}
        assert {f"dem.{step}.restart", "U", "p", "phi", "eps"} <= names
        assert checkpoints.problems(out, out / "checkpoints" / f"ckpt-{step}.json") == []
    assert summary["newest_checkpoint"] == {"dem_step": 8000, "cfd_time": "0.002"}


def test_the_summary_names_no_path_outside_the_run_folder(checkpointed_run):
    # A run folder is moved, archived and published: its logs are named from inside it.
    out, _case, summary = checkpointed_run
    assert summary["logs"] == {"dem": "dem/log.liggghts", "cfd": "cfd/log.pcddFoam"}
    assert str(out.resolve()) not in (out / "summary.json").read_text()


def test_a_checkpoint_cut_short_or_changed_is_passed_over(checkpointed_run, tmp_path):
    import shutil
    out, _case, _summary = checkpointed_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    restart = copy / "dem" / "checkpoints" / "dem.8000.restart"
    restart.write_bytes(restart.read_bytes()[: restart.stat().st_size // 2])  # cut short, as by a kill
    newest, passed = checkpoints.newest_complete(copy)
    assert newest["dem_step"] == 6000
    assert len(passed) == 1 and "ckpt-8000.json" in passed[0] and "the manifest says" in passed[0]
    gas_u = copy / "cfd" / newest["cfd_time"] / "U"
    gas_u.write_text(gas_u.read_text().replace("(", "( ", 1))  # one byte more: changed
    newest, passed = checkpoints.newest_complete(copy)
    assert newest["dem_step"] == 4000 and len(passed) == 2


def test_the_summary_times_every_run_of_a_checkpointed_input(checkpointed_run):
    """A checkpointed run is four LIGGGHTS runs: the DEM loop time in
    summary.json is the sum of their "Loop time" lines, not the last."""
    import re
    out, _case, summary = checkpointed_run
    loops = [float(v) for v in re.findall(r"^Loop time of (\S+) on", (out / "dem" / "log.liggghts").read_text(),
                                          re.MULTILINE)]
    assert len(loops) == 4
    assert summary["timings_s"]["dem_loop"] == pytest.approx(sum(loops), rel=1e-12)
    pair = summary["timings_s"]["phases"]["dem"]["liggghts pair forces"]
    assert 0 < pair < sum(loops)
