"""Continuing a coupled run from its newest checkpoint:
`liggfoam run --resume RUN_DIR` after kill -9 of the launcher, of
liggghts-pcdd and of pcddFoam at random steps of the smoke case, and after
a clean stop (SIGTERM), against the same case run without interruption.

From a periodic checkpoint the continued run equals the uninterrupted one
bit for bit: its final particle snapshot (in id order), G_s windows,
removals, porosity probes and final gas fields are the same bytes. (A checkpointed run is a
chain of LIGGGHTS runs with a write_restart between them, so that a
continued run's set-up is the one the uninterrupted run does; restart
files keep every state the toolkit's styles have, the simulated time, and
the run gives pair_style again, whose model settings LIGGGHTS's restart
files do not all keep.) From a clean stop, between two periodic
checkpoints, the continued run has one LIGGGHTS run boundary more than
the uninterrupted one (a set-up recomputes the tangential contact forces
of that step: a real but tiny perturbation that the granular flow then
amplifies): asserted within G_s windows 10 % + 1 particle, mean v_y 1 %,
the particle count equal. The same holds on the overlapped schedule,
where pcddFoam, continued from its time folder, answers the first exchange
with the gas at the particles of that exchange instead of the one before
(which it does not have): one exchange of gas at positions 8 DEM steps
later.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from liggfoam.runs import checkpoints, run_outputs, series_file
from liggfoam.base import paths

SMOKE = paths.CASES / "smoke"
CLI = [sys.executable, "-m", "liggfoam.cli"]
# Checkpoints at DEM steps 2000, 4000, 6000 (and the end, 8000). The codes
# end a second or more after the launcher's death (Open MPI's mpirun ends
# them); the gas logs every step here, which keeps its steps as slow as
# before the log interval, so that a kill lands mid-run and not after the
# smoke run's last step.
SLOW_GAS = ["--set", "gas_log_every=1"]
SETTINGS = ["--set", "checkpoint_every=5e-4", *SLOW_GAS]
END_STEP = 8000


def _cli(*args, **kwargs):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=300, **kwargs)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("resume") / "whole"
    done = _cli("run", str(SMOKE), "--out", str(out), *SETTINGS)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    return out


def _thermo_step(run_dir: Path) -> int:
    try:
        rows = re.findall(r"^\s*(\d+)\s+\S+\s+\d+\s", (run_dir / "dem" / "log.liggghts").read_text(), re.MULTILINE)
    except FileNotFoundError:
        return -1
    return int(rows[-1]) if rows else -1


def _code_pids(run_dir: Path) -> dict[str, list[int]]:
    """liggghts-pcdd (by its working folder) and pcddFoam (by its -case) of a run."""
    found = {"dem": [], "cfd": []}
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().split(b"\0")
            cwd = os.readlink(proc / "cwd")
        except OSError:
            continue
        exe = Path(cmd[0].decode(errors="replace")).name
        if exe == "liggghts-pcdd" and cwd == str(run_dir / "dem"):
            found["dem"].append(int(proc.name))
        elif exe == "pcddFoam" and str(run_dir / "cfd").encode() in cmd:
            found["cfd"].append(int(proc.name))
    return found


def _start_and_wait_for(run_dir: Path, step: int, resume: bool = False, settings=SETTINGS) -> subprocess.Popen:
    args = ["run", "--resume", str(run_dir)] if resume else ["run", str(SMOKE), "--out", str(run_dir), *settings]
    launcher = subprocess.Popen(CLI + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _thermo_step(run_dir) < step:
        assert launcher.poll() is None, "the run ended before the step to stop it at"
        assert time.monotonic() < deadline
        time.sleep(0.003)
    return launcher


def _wait_until_no_code_runs(run_dir: Path) -> None:
    deadline = time.monotonic() + 60
    while any(_code_pids(run_dir).values()):
        assert time.monotonic() < deadline, f"a code of the killed run is still running: {_code_pids(run_dir)}"
        time.sleep(0.1)


_SAME_BYTES = ("dem/outlet_flux.csv", "dem/outlet_removed.csv", "cfd/postProcessing/porosityProbes.csv",
               "cfd/0.002/U", "cfd/0.002/p", "cfd/0.002/eps")


def _snapshot(run_dir: Path, step: int, drop: str | None = None) -> dict[str, list]:
    """The snapshot of DEM step ``step`` (from the series file or a text dump),
    its columns in id order (LIGGGHTS writes them in memory order, which a
    restart's set-up sorts differently), without the column named ``drop``:
    equal dicts are equal snapshots, value for value."""
    found = dict(run_outputs.complete_snapshots(run_dir))
    assert step in found, f"{run_dir}: no snapshot of step {step} (has {sorted(found)})"
    parts = run_outputs.read_particles(found[step], 1.0)
    return {name: values.tolist() for name, values in parts.columns.items() if name != drop}


def _snapshot_steps(folder: Path) -> list[int]:
    """The steps of every snapshot a folder holds, in its series file or as text."""
    return sorted([s for s, _ in series_file.stored_snapshots(folder)] + [s for s, _ in run_outputs.snapshot_files(folder)])


def _compare_with_reference(reference: Path, resumed: Path, checkpoint_step: int, exact: bool = True) -> dict:
    case = run_outputs.load_inputs(resumed)
    summary = json.loads((resumed / "summary.json").read_text())
    whole = json.loads((reference / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["final"]["step"] == END_STEP
    assert summary["resumed"][-1]["dem_step"] == checkpoint_step
    # The checkpoint's state, written again by the continued run, is the
    # uninterrupted run's. Its whole force (fy) is the set-up's: LIGGGHTS
    # computes the contacts at a run's set-up without advancing their
    # tangential history, so that column alone is not the step's.
    if checkpoint_step % case.dump_every == 0:
        assert _snapshot(resumed, checkpoint_step, drop="force_y") == _snapshot(reference, checkpoint_step,
                                                                                drop="force_y")
    if exact:
        assert _snapshot(resumed, END_STEP) == _snapshot(reference, END_STEP)
        for name in _SAME_BYTES:
            assert (resumed / name).read_bytes() == (reference / name).read_bytes(), name
    # every snapshot and gas write once, none lost at the resume (a stop's
    # checkpoint is a gas write more)
    assert _snapshot_steps(resumed) == _snapshot_steps(reference)
    np.testing.assert_array_equal(series_file.stored_gas_times(resumed),
                                  [0.0] + [t for t, _ in run_outputs.field_times(resumed)])
    # ... the values the cut kept as they were stored (p in Pa, rho_g p of the folder)
    import h5py
    with h5py.File(resumed / "series.h5", "r") as f:
        for k, (_, folder) in enumerate(run_outputs.field_times(resumed), start=1):
            cells = run_outputs.read_cells(folder, case.nx, case.ny)
            np.testing.assert_array_equal(f["gas/eps"][k], cells.eps)
            np.testing.assert_array_equal(f["gas/p"][k], case.rho_gas * cells.p)
    a, b = run_outputs.flux_series(reference), run_outputs.flux_series(resumed)
    assert np.array_equal(a["window_end"], b["window_end"])
    before = a["window_end"] <= checkpoint_step * case.dem_dt + 1e-12
    assert np.array_equal(a["particles_removed"][before], b["particles_removed"][before])
    assert np.all(np.abs(a["particles_removed"] - b["particles_removed"]) <= 0.1 * a["particles_removed"] + 1)
    assert summary["final"]["particles"] == whole["final"]["particles"]
    vy = (summary["final"]["mean_vy"], whole["final"]["mean_vy"])
    assert vy[0] == pytest.approx(vy[1], rel=1e-2)
    # One series each, in step order, with no gap or repeat at the resume.
    table = run_outputs.thermo_table((resumed / "dem" / "log.liggghts").read_text())
    rows = sorted(set(range(0, END_STEP + 1, case.thermo_every)) | {checkpoint_step})  # a row where it resumed
    assert np.array_equal(table["step"], rows)
    probe_times = run_outputs.probe_series(resumed)[0]
    assert np.array_equal(probe_times, run_outputs.probe_series(reference)[0])
    return {"G_s": b["particles_removed"].tolist(), "mean_vy": vy}


# Five kills of each (the launcher, liggghts-pcdd, pcddFoam) at steps drawn
# once (seeded) between the first checkpoint and the end.
_RANDOM = random.Random(20261214)
KILLS = [(who, _RANDOM.randrange(2100, 7600)) for who in ("launcher", "dem", "cfd") for _ in range(5)]


@pytest.mark.parametrize("who,step", KILLS, ids=[f"{w}-at-{s}" for w, s in KILLS])
def test_kill_9_then_resume(reference, tmp_path, who, step):
    run_dir = tmp_path / "run"
    launcher = _start_and_wait_for(run_dir, step)
    killed_at = _thermo_step(run_dir)
    if who == "launcher":
        os.kill(launcher.pid, signal.SIGKILL)
    else:
        for pid in _code_pids(run_dir)[who]:
            os.kill(pid, signal.SIGKILL)
    launcher.wait(120)
    assert launcher.returncode != 0
    _wait_until_no_code_runs(run_dir)
    if who != "launcher":  # the launcher saw the failure and says how to go on
        summary = json.loads((run_dir / "summary.json").read_text())
        assert summary["status"] == "failed" and "resume_with" in summary
    # The newest checkpoint both codes had written by the kill.
    expected = max((s for s in (2000, 4000, 6000) if s < killed_at), default=None)
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    got = json.loads((run_dir / "summary.json").read_text())["resumed"][-1]["dem_step"]
    assert got in (expected, killed_at // 2000 * 2000)  # the newest at the kill, or the one before it
    result = _compare_with_reference(reference, run_dir, got)
    # What the killed run wrote after the checkpoint is kept aside.
    superseded = run_dir / "superseded-1"
    assert (superseded / "dem" / "log.liggghts").is_file()
    later = _snapshot_steps(superseded)
    assert all(s >= got for s in later)
    assert _snapshot_steps(run_dir) == list(range(0, END_STEP + 1, 800))  # none lost, none twice
    print(f"\n  {who} killed at step {killed_at}: resumed from {got}; G_s windows {result['G_s']}, "
          f"mean v_y {result['mean_vy'][0]:.6g} (uninterrupted {result['mean_vy'][1]:.6g})")


def test_sigterm_stops_with_a_checkpoint_that_resumes(reference, tmp_path):
    run_dir = tmp_path / "run"
    launcher = _start_and_wait_for(run_dir, 3000)
    launcher.send_signal(signal.SIGTERM)
    assert launcher.wait(120) == 1
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["status"] == "stopped" and summary["exit_status"] == {"dem": 0, "cfd": 0}
    stop_step = summary["final"]["step"]
    assert 3000 < stop_step < END_STEP and stop_step % 8 == 1  # the step after the exchange it saw the request at
    assert summary["newest_checkpoint"]["dem_step"] == stop_step
    assert checkpoints.problems(run_dir, run_dir / "checkpoints" / f"ckpt-{stop_step}.json") == []
    assert not (run_dir / "STOP").exists()
    # open_run on the run stopped half way: what is complete, and no more
    import liggfoam
    stopped = liggfoam.open_run(run_dir)
    assert stopped.status == "stopped"
    snapshots = run_outputs.complete_snapshots(run_dir)
    assert len(snapshots) < END_STEP // stopped.case.dump_every + 1
    np.testing.assert_array_equal(stopped.particles_times(), [s * stopped.case.dem_dt for s, _ in snapshots])
    gas = stopped.gas()
    assert list(gas.time.values) == [t for t, _ in run_outputs.field_times(run_dir)]
    # the gas's clock: at most one exchange (one CFD step) past the particles' at the stop
    assert 0 < gas.sizes["time"] and gas.time.values[-1] <= stop_step * stopped.case.dem_dt + stopped.case.cfd_dt + 1e-12
    # The gas dictionaries as an older toolkit wrote them (its controlDict read
    # the CFD step as $deltaT): resuming writes today's, or pcddFoam would stop.
    control = run_dir / "cfd" / "system" / "controlDict"
    control.write_text(control.read_text().replace("$cfdDt;", "$deltaT;"))
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:]
    result = _compare_with_reference(reference, run_dir, stop_step, exact=False)
    print(f"\n  stopped at step {stop_step}: G_s windows {result['G_s']}, mean v_y {result['mean_vy'][0]:.6g} "
          f"(uninterrupted {result['mean_vy'][1]:.6g})")


def test_a_truncated_newest_checkpoint_falls_back_to_the_one_before(reference, tmp_path):
    run_dir = tmp_path / "run"
    launcher = _start_and_wait_for(run_dir, 6800)
    os.kill(launcher.pid, signal.SIGKILL)
    launcher.wait(60)
    _wait_until_no_code_runs(run_dir)
    newest = checkpoints.restart_steps(run_dir)[-1]
    assert newest == 6000
    # Its manifest, as the launcher of a longer run writes it while it goes
    # (every 5 s), then the file cut short.
    checkpoints.write_manifests(run_dir, run_outputs.load_inputs(run_dir), settled_only=True, ended=True)
    assert (run_dir / "checkpoints" / "ckpt-6000.json").is_file()
    restart = run_dir / "dem" / "checkpoints" / f"dem.{newest}.restart"
    restart.write_bytes(restart.read_bytes()[: restart.stat().st_size // 3])
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:]
    assert "checkpoint passed over: ckpt-6000.json: dem/checkpoints/dem.6000.restart" in done.stdout
    summary = json.loads((run_dir / "summary.json").read_text())
    assert "the manifest says" in summary["resumed"][-1]["passed_over"][0]
    _compare_with_reference(reference, run_dir, 4000)
    # The cut file is kept aside with what came after the checkpoint used.
    assert (run_dir / "superseded-1" / "dem" / "checkpoints" / "dem.6000.restart").is_file()


def test_resume_refuses_with_a_reason(reference, tmp_path):
    done = _cli("run", "--resume", str(reference))
    assert done.returncode == 2 and "the run is complete, nothing to resume" in done.stderr + done.stdout
    plain = tmp_path / "plain"
    launcher = subprocess.Popen(CLI + ["run", str(SMOKE), "--out", str(plain)], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    while _thermo_step(plain) < 2400:
        time.sleep(0.003)
    os.kill(launcher.pid, signal.SIGKILL)
    launcher.wait(60)
    _wait_until_no_code_runs(plain)
    done = _cli("run", "--resume", str(plain))
    assert done.returncode == 2 and "no checkpoint to resume from (the case writes none" in done.stderr + done.stdout
    shutil.rmtree(plain)
    done = _cli("run", "--resume", str(tmp_path / "nothing"))
    assert done.returncode == 2 and "not a liggfoam run folder" in done.stderr + done.stdout
    done = _cli("run", str(SMOKE), "--resume", str(reference))
    assert done.returncode != 0 and "takes no case" in done.stderr + done.stdout


def test_if_needed_resumes_an_unfinished_run_from_its_checkpoint(reference, tmp_path):
    """`liggfoam run --if-needed` (and so `liggfoam batch`) goes on from the
    newest checkpoint of an unfinished run of the same inputs instead of
    running it again."""
    run_dir = tmp_path / "run"
    launcher = _start_and_wait_for(run_dir, 4500)
    os.kill(launcher.pid, signal.SIGKILL)
    launcher.wait(60)
    _wait_until_no_code_runs(run_dir)
    done = _cli("run", str(SMOKE), "--out", str(run_dir), *SETTINGS, "--if-needed")
    assert done.returncode == 0, done.stdout[-3000:]
    assert "unfinished run, resumed from its newest checkpoint" in done.stdout
    _compare_with_reference(reference, run_dir, 4000)
    assert not list(tmp_path.glob("run.incomplete-*"))  # not set aside and rerun


def test_a_resumed_run_killed_in_turn_resumes_again(reference, tmp_path):
    run_dir = tmp_path / "run"
    for resume, step in ((False, 2500), (True, 5000)):
        launcher = _start_and_wait_for(run_dir, step, resume=resume)
        os.kill(launcher.pid, signal.SIGKILL)
        launcher.wait(60)
        _wait_until_no_code_runs(run_dir)
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:]
    _compare_with_reference(reference, run_dir, 4000)
    resumed = json.loads((run_dir / "summary.json").read_text())["resumed"]
    assert [(r["dem_step"], r["superseded"]) for r in resumed] == [(2000, "superseded-1"), (4000, "superseded-2")]


def test_an_overlapped_run_resumes_within_one_exchange_of_lag(tmp_path):
    settings = SETTINGS + ["--set", "coupling_schedule=overlapped"]
    whole = tmp_path / "whole"
    done = _cli("run", str(SMOKE), "--out", str(whole), *settings)
    assert done.returncode == 0, done.stdout[-2000:]
    run_dir = tmp_path / "run"
    launcher = _start_and_wait_for(run_dir, 4500, settings=settings)
    os.kill(launcher.pid, signal.SIGKILL)
    launcher.wait(60)
    _wait_until_no_code_runs(run_dir)
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:]
    result = _compare_with_reference(whole, run_dir, 4000, exact=False)
    print(f"\n  overlapped, resumed from 4000: G_s windows {result['G_s']}, mean v_y {result['mean_vy'][0]:.6g} "
          f"(uninterrupted {result['mean_vy'][1]:.6g})")


PERIODIC_SETTINGS = ["--set", "height=2.5e-3", "--set", "ny=10", "--set", "probe_height=1.125e-3",
                     "--set", "end_time=2e-3", "--set", "checkpoint_every=5e-4", "--set", "dump_every=800",
                     "--set", "cfd_write_every=250", "--set", "thermo_every=400", "--set", "probe_every=0",
                     "--set", "coupling_schedule=lockstep", *SLOW_GAS]


def test_a_periodic_run_resumes_exactly(tmp_path):
    """A periodic riser killed after a checkpoint and resumed: its mean
    pressure gradient is the checkpoint's (TIME/meanFlowDrive), so the
    particles and the gas at the end are the uninterrupted run's, byte for
    byte."""
    periodic = paths.CASES / "periodic"
    whole = tmp_path / "whole"
    done = _cli("run", str(periodic), "--out", str(whole), *PERIODIC_SETTINGS)
    assert done.returncode == 0, done.stdout[-2000:]
    run_dir = tmp_path / "run"
    launcher = subprocess.Popen(CLI + ["run", str(periodic), "--out", str(run_dir), *PERIODIC_SETTINGS],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _thermo_step(run_dir) < 4400:
        assert launcher.poll() is None and time.monotonic() < deadline
        time.sleep(0.003)
    os.kill(launcher.pid, signal.SIGKILL)
    launcher.wait(60)
    _wait_until_no_code_runs(run_dir)
    assert (run_dir / "cfd" / "0.001" / "meanFlowDrive").is_file()
    done = _cli("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stdout[-3000:]
    assert json.loads((run_dir / "summary.json").read_text())["resumed"][-1]["dem_step"] == 4000
    assert _snapshot(run_dir, END_STEP) == _snapshot(whole, END_STEP)
    for name in ("cfd/0.002/U", "cfd/0.002/p", "cfd/0.002/eps", "cfd/0.002/meanFlowDrive"):
        assert (run_dir / name).read_bytes() == (whole / name).read_bytes(), name


def test_a_complete_run_extended_equals_one_run_to_the_later_time(reference, tmp_path):
    """`liggfoam run --resume RUN_DIR --end-time T`: the smoke case made to
    1 ms (a periodic checkpoint of a run to 2 ms) and extended to 2 ms is the
    run made to 2 ms at once: the final snapshot in id order, the flux
    windows, removals, probes and final gas fields the same bytes; its
    inputs are the longer run's, its resumes say from what end time."""
    run_dir = tmp_path / "run"
    short = _cli("run", str(SMOKE), "--out", str(run_dir), *SETTINGS, "--end-time", "1e-3")
    assert short.returncode == 0, short.stdout[-2000:] + short.stderr[-2000:]
    refused = _cli("run", "--resume", str(run_dir))  # complete: nothing to resume without a later end
    assert refused.returncode == 2 and "--end-time T runs it further" in refused.stderr
    earlier = _cli("run", "--resume", str(run_dir), "--end-time", "5e-4")
    assert earlier.returncode == 2 and "is not later than the run's end time 0.001 s" in earlier.stderr
    longer = _cli("run", "--resume", str(run_dir), "--end-time", "2e-3")
    assert longer.returncode == 0, longer.stdout[-3000:] + longer.stderr[-3000:]
    assert "not be its bytes" not in longer.stdout
    _compare_with_reference(reference, run_dir, END_STEP // 2, exact=True)
    assert run_outputs.load_inputs(run_dir) == run_outputs.load_inputs(reference)
    resumed = json.loads((run_dir / "summary.json").read_text())["resumed"]
    assert resumed[-1]["end_time"] == {"from": 1e-3, "to": 2e-3}


def test_a_branch_starts_from_a_checkpoint_with_changed_inputs(reference, tmp_path):
    """`liggfoam branch RUN_DIR --from T --out NEW --set KEY=VALUE`: from the
    smoke reference's checkpoint at 1 ms, a branch that changes nothing is
    the reference from there on to the byte; one without attraction
    (hamaker = 0) keeps the state at 1 ms, then goes its own way, its
    summary naming the parent. A changed grid is refused with one line,
    exit 2, nothing written; so is a time with no checkpoint."""
    same = tmp_path / "same"
    done = _cli("branch", str(reference), "--from", "1e-3", "--out", str(same))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    _compare_with_reference(reference, same, END_STEP // 2, exact=True)
    summary = json.loads((same / "summary.json").read_text())
    assert summary["parent"]["parent"] == str(reference) and summary["parent"]["dem_step"] == END_STEP // 2
    assert summary["parent"]["changed"] == {}

    loose = tmp_path / "loose"
    done = _cli("branch", str(reference), "--from", "1e-3", "--out", str(loose), "--set", "hamaker=0")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert run_outputs.load_inputs(loose).hamaker == 0.0
    assert json.loads((loose / "summary.json").read_text())["parent"]["changed"] == {"hamaker": [1e-20, 0.0]}
    at = END_STEP // 2
    assert _snapshot(loose, at, drop="force_y") == _snapshot(reference, at, drop="force_y")
    assert _snapshot(loose, END_STEP) != _snapshot(reference, END_STEP)

    for args, message in ((["--set", "nx=8"], "nx: fixed by the checkpoint (the checkpoint's mesh and box)"),
                          (["--set", "nosuch=1"], "nosuch: unknown key"),
                          (["--from", "7e-4"], "no complete checkpoint at t = 0.0007 s (complete ones: 0.0005, ")):
        target = tmp_path / "refused"
        argv = ["branch", str(reference), "--out", str(target)] + (["--from", "1e-3"] if "--from" not in args else [])
        refused = _cli(*argv, *args)
        assert refused.returncode == 2 and message in refused.stderr, refused.stderr
        assert refused.stderr.count("\n") == 1 and not target.exists()
