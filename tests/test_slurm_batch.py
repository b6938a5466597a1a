"""Batches on Slurm (liggfoam batch --scheduler slurm), against a real
one-node cluster the fixture starts from Debian's slurm-wlm and munge
(tools/slurm_local.sh) and stops: a sweep of two smoke variants gives the
local batch's outputs to the byte; a run told to stop before its time limit
is continued by the job it submits and ends as the uninterrupted run does;
--cancel stops a run cleanly with nothing of it left running; a run whose
input went bad after submission is reported failed, with the reason, and
not resubmitted. The fixture checks that no daemon, job process or port of
the cluster is left behind."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.runs import run_outputs

from conftest import processes_of

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"
SLURM_LOCAL = paths.ROOT / "tools" / "slurm_local.sh"
# A run's outputs that are the same to the byte wherever it ran (the logs and
# the LIGGGHTS input hold the machine's paths and timings).
NOT_COMPARED = {"log.liggghts", "screen.txt", "log.pcddFoam", "log.blockMesh", "in.liggghts"}


def _port_free(port: int) -> bool:
    """Nothing listens on it (connections closing in TIME_WAIT may remain)."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
            s.listen()
        except OSError:
            return False
    return True


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cluster")
    up = subprocess.run(["bash", str(SLURM_LOCAL), "up", str(folder)], capture_output=True, text=True, timeout=120)
    assert up.returncode == 0, up.stdout + up.stderr
    conf = folder / "etc" / "slurm.conf"
    ports = [int(re.search(rf"^{key}=(\d+)$", conf.read_text(), re.M).group(1))
             for key in ("SlurmctldPort", "SlurmdPort")]
    yield {"folder": folder, "env": dict(os.environ, SLURM_CONF=str(conf))}
    down = subprocess.run(["bash", str(SLURM_LOCAL), "down", str(folder)], capture_output=True, text=True,
                          timeout=180)
    assert down.returncode == 0, down.stdout + down.stderr
    deadline = time.monotonic() + 20
    while processes_of(folder, environment=True) and time.monotonic() < deadline:
        time.sleep(0.5)
    assert processes_of(folder, environment=True) == [], "left running"
    assert all(_port_free(p) for p in ports), f"a port of the cluster is still taken: {ports}"


def _liggfoam(cluster, *args, timeout=600):
    return subprocess.run([str(LIGGFOAM), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=cluster["env"])


def _sweep(folder: Path, base: Path, body: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "sweep.toml"
    path.write_text(f'base = "{base}"\nout = "runs"\n{body}')
    return path


def _outputs(run_dir: Path) -> dict[str, bytes]:
    """Every output's bytes; the series file's by array (HDF5 keeps the
    objects' creation times in the file)."""
    import h5py
    out = {str(p.relative_to(run_dir)): p.read_bytes() for p in sorted(run_dir.rglob("*"))
           if p.is_file() and p.name not in NOT_COMPARED
           and p.relative_to(run_dir).parts[0] in ("dem", "cfd", "post", "vtk")}
    if (run_dir / "series.h5").is_file():
        with h5py.File(run_dir / "series.h5", "r") as f:
            f.visititems(lambda name, item: out.__setitem__(f"series.h5:{name}", item[...].tobytes())
                         if isinstance(item, h5py.Dataset) else None)
    return out


def _record(sweep: Path, name: str) -> dict:
    return json.loads((sweep.parent / "runs" / "slurm" / f"{name}.json").read_text())


def _table(sweep: Path) -> list[dict]:
    with open(sweep.parent / "runs" / "batch_summary.csv") as f:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(f)]


def _wait_for(predicate, seconds: float, what: str):
    deadline = time.monotonic() + seconds
    while not predicate():
        assert time.monotonic() < deadline, f"{what} did not happen in {seconds} s"
        time.sleep(0.2)


TWO_SEEDS = "[set]\nend_time = 1e-3\n[variants.seed_1]\nseed = 1\n[variants.seed_2]\nseed = 2\n"
# long enough (about 15 s on a quiet machine) that a signal sent after its
# second checkpoint lands while it goes
LONGER_END = "0.04"
LONGER = f"[set]\nend_time = {LONGER_END}\ncheckpoint_every = 0.001\n[variants.longer]\nseed = 1\n"


def test_a_sweep_through_slurm_equals_the_local_batch(cluster, tmp_path):
    on_slurm = _sweep(tmp_path / "slurm", paths.CASES / "smoke", TWO_SEEDS)
    local = _sweep(tmp_path / "local", paths.CASES / "smoke", TWO_SEEDS)
    submitted = _liggfoam(cluster, "batch", on_slurm, "--scheduler", "slurm", "--wait")
    assert submitted.returncode == 0, submitted.stdout + submitted.stderr
    assert submitted.stdout.count("submitted seed_") == 2
    here = _liggfoam(cluster, "batch", local)
    assert here.returncode == 0, here.stdout + here.stderr
    for name in ("seed_1", "seed_2"):
        assert [j["ended"] for j in _record(on_slurm, name)["jobs"]] == ["complete"]
        a, b = _outputs(on_slurm.parent / "runs" / name), _outputs(local.parent / "runs" / name)
        assert sorted(a) == sorted(b) and len(a) > 20
        assert [k for k in a if a[k] != b[k]] == []
        assert (on_slurm.parent / "runs" / name / "report.html").is_file()
    assert _table(on_slurm) == _table(local)
    status = _liggfoam(cluster, "batch", on_slurm, "--status")
    assert re.search(r"^seed_1\s+complete\s+job \d+$", status.stdout, re.M), status.stdout
    # submitted again: both complete, nothing goes to the queue
    again = _liggfoam(cluster, "batch", on_slurm, "--scheduler", "slurm")
    assert again.returncode == 0 and "0 job(s) submitted" in again.stdout, again.stdout
    # the codes started by srun (mpi_launcher), one job step each in a job of
    # one task per rank: the same bytes as under mpirun
    by_srun = _sweep(tmp_path / "srun", paths.CASES / "smoke",
                     '[set]\nend_time = 1e-3\nmpi_launcher = "srun"\n[variants.seed_1]\nseed = 1\n')
    submitted = _liggfoam(cluster, "batch", by_srun, "--scheduler", "slurm", "--wait")
    assert submitted.returncode == 0, submitted.stdout + submitted.stderr
    script = (by_srun.parent / "runs" / "slurm" / "seed_1.sbatch").read_text()
    assert "#SBATCH --ntasks=2\n#SBATCH --cpus-per-task=1\n" in script
    assert "started by Slurm's srun" in (by_srun.parent / "runs" / "logs" / "seed_1.log").read_text()
    a, b = _outputs(by_srun.parent / "runs" / "seed_1"), _outputs(local.parent / "runs" / "seed_1")
    assert sorted(a) == sorted(b) and [k for k in a if a[k] != b[k]] == []


def test_a_run_stopped_before_its_time_limit_is_continued_by_its_next_job(cluster, tmp_path):
    sweep = _sweep(tmp_path / "chain", paths.CASES / "smoke", LONGER)
    run_dir = sweep.parent / "runs" / "longer"
    submitted = _liggfoam(cluster, "batch", sweep, "--scheduler", "slurm")
    assert submitted.returncode == 0, submitted.stdout + submitted.stderr
    job = re.search(r"job (\d+)", submitted.stdout).group(1)
    _wait_for(lambda: len(list((run_dir / "checkpoints").glob("ckpt-*.json"))) >= 2, 120, "two checkpoints")
    # Slurm's warning before the limit (--signal=B:TERM@grace), sent now
    subprocess.run(["scancel", "--batch", "--signal=TERM", job], check=True, env=cluster["env"])
    followed = _liggfoam(cluster, "batch", sweep, "--wait")
    assert followed.returncode == 0, followed.stdout + followed.stderr
    jobs = _record(sweep, "longer")["jobs"]
    assert [j["ended"] for j in jobs] == ["stopped", "complete"]
    assert jobs[0]["reason"] == f"time limit: continued by job {jobs[1]['id']}" and jobs[1]["after"] == job
    resumed = json.loads((run_dir / "resumes.json").read_text())
    assert len(resumed) == 1 and resumed[0]["dem_step"] > 0
    # the uninterrupted run, here
    whole = tmp_path / "whole"
    straight = _liggfoam(cluster, "run", paths.CASES / "smoke", "--out", whole, "--set", f"end_time={LONGER_END}",
                         "--set", "checkpoint_every=0.001")
    assert straight.returncode == 0, straight.stdout + straight.stderr
    (step, last), (whole_step, whole_last) = run_outputs.complete_snapshots(run_dir)[-1], \
        run_outputs.complete_snapshots(whole)[-1]
    assert step == whole_step
    a, b = run_outputs.read_particles(last, 1.0), run_outputs.read_particles(whole_last, 1.0)
    assert a.columns.keys() == b.columns.keys()
    assert all(np.array_equal(a[name], b[name]) for name in a.columns)
    for series in ("outlet_flux.csv", "outlet_removed.csv"):
        assert (run_dir / "dem" / series).read_bytes() == (whole / "dem" / series).read_bytes()


def test_cancel_stops_a_run_cleanly_and_leaves_nothing_running(cluster, tmp_path):
    sweep = _sweep(tmp_path / "cancel", paths.CASES / "smoke", LONGER.replace(LONGER_END, "0.05"))
    run_dir = sweep.parent / "runs" / "longer"
    submitted = _liggfoam(cluster, "batch", sweep, "--scheduler", "slurm")
    assert submitted.returncode == 0, submitted.stdout + submitted.stderr
    _wait_for(lambda: any((run_dir / "checkpoints").glob("ckpt-*.json")), 120, "a checkpoint")
    cancelled = _liggfoam(cluster, "batch", sweep, "--cancel")
    assert cancelled.returncode == 0 and "asked to stop" in cancelled.stdout, cancelled.stdout + cancelled.stderr
    followed = _liggfoam(cluster, "batch", sweep, "--wait")
    assert followed.returncode == 1, followed.stdout + followed.stderr  # not complete
    jobs = _record(sweep, "longer")["jobs"]
    assert len(jobs) == 1 and jobs[0]["ended"] == "stopped" and "cancelled" in jobs[0]["reason"]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["status"] == "stopped" and summary["newest_checkpoint"]["dem_step"] > 0
    assert "resume_with" in summary
    assert processes_of(run_dir, environment=True) == []
    status = _liggfoam(cluster, "batch", sweep, "--status")
    assert re.search(r"^longer\s+stopped\s+job \d+: cancelled", status.stdout, re.M), status.stdout


def test_a_run_whose_input_went_bad_is_failed_with_its_reason_and_not_resubmitted(cluster, tmp_path):
    base = tmp_path / "case"
    shutil.copytree(paths.CASES / "smoke", base)
    sweep = _sweep(tmp_path / "bad", base, "[set]\nend_time = 1e-3\n[variants.planted]\nseed = 1\n")
    # held back two seconds, long enough to spoil its input first
    submitted = _liggfoam(cluster, "batch", sweep, "--scheduler", "slurm", "--sbatch-arg=--begin=now+2")
    assert submitted.returncode == 0, submitted.stdout + submitted.stderr
    text = (base / "case.toml").read_text()
    (base / "case.toml").write_text(text.replace("nx = 4", "nx = 0"))
    followed = _liggfoam(cluster, "batch", sweep, "--wait")
    assert followed.returncode == 1
    jobs = _record(sweep, "planted")["jobs"]
    assert len(jobs) == 1 and jobs[0]["ended"] == "failed"
    assert "nx: must be a whole number >= 1" in jobs[0]["reason"]
    status = _liggfoam(cluster, "batch", sweep, "--status")
    assert re.search(r"^planted\s+failed\s+job \d+: .*nx: must be", status.stdout, re.M), status.stdout
    assert not (sweep.parent / "runs" / "planted").exists()  # nothing was made


def test_the_job_script_asks_for_the_runs_cores_and_the_warning(cluster, tmp_path):
    sweep = _sweep(tmp_path / "script", paths.CASES / "smoke",
                   "[set]\nend_time = 1e-3\ndem_ranks = 2\n[variants.wide]\nseed = 1\n")
    from liggfoam.batch import slurm, sweep as sweeps
    loaded = sweeps.load_sweep(sweep)
    text = slurm.job_script(loaded, loaded.runs()[0],
                            slurm.SlurmOptions(partition="local", time="10", extra=("--mem=1G",), grace=90))
    for line in ("#SBATCH --cpus-per-task=3", "#SBATCH --signal=B:TERM@90", "#SBATCH --partition=local",
                 "#SBATCH --time=10", "#SBATCH --mem=1G", "#SBATCH --ntasks=1"):
        assert line in text.splitlines()
    assert text.splitlines()[-1].startswith("exec ") and "liggfoam.batch.slurm_job" in text


@pytest.mark.parametrize("args, message", [
    (["--partition", "x"], "--partition: needs --scheduler slurm"),
    (["--scheduler", "slurm", "--parallel", "2"], "--parallel: for local batches"),
    (["--status", "--cancel"], "do not go together"),
    (["--scheduler", "slurm", "--sbatch-arg=mem=1G"], "is not one sbatch option"),
])
def test_bad_options_exit_2_naming_the_option(cluster, tmp_path, args, message):
    sweep = _sweep(tmp_path / "opts", paths.CASES / "smoke", "[set]\nend_time = 1e-3\n")
    result = _liggfoam(cluster, "batch", sweep, *args)
    assert result.returncode == 2 and message in result.stderr, result.stdout + result.stderr
    assert not list(sweep.parent.rglob("*.sbatch"))


def test_a_run_larger_than_any_node_needs_srun(cluster, tmp_path):
    """Under mpirun a run's ranks share one node: more than the largest node
    has (this one: nproc) is refused before anything is submitted, naming
    the run and the way out (mpi_launcher = "srun", which may span nodes)."""
    ranks = os.cpu_count() + 1
    sweep = _sweep(tmp_path / "big", paths.CASES / "smoke",
                   f"[set]\nend_time = 1e-3\ndem_ranks = {ranks - 1}\ncfd_ranks = 1\n[variants.wide]\nseed = 1\n")
    result = _liggfoam(cluster, "batch", sweep, "--scheduler", "slurm")
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"wide: {ranks} ranks, but the largest node has {os.cpu_count()} CPUs" in result.stderr
    assert 'mpi_launcher = "srun"' in result.stderr and not (sweep.parent / "runs" / "slurm").exists()


def test_without_slurm_the_error_says_so(tmp_path):
    """A missing tool is no bad input: exit 1 (2 is the user's input's), with the cause."""
    sweep = _sweep(tmp_path / "none", paths.CASES / "smoke", "[set]\nend_time = 1e-3\n")
    env = dict(os.environ, PATH=str(Path(os.__file__).parent))  # a PATH without Slurm's tools
    result = subprocess.run([str(LIGGFOAM), "batch", str(sweep), "--scheduler", "slurm"], capture_output=True,
                            text=True, env=env, timeout=120)
    assert result.returncode == 1 and "sbatch not found" in result.stderr, result.stderr


def test_a_job_killed_from_outside_shows_slurm_own_end(cluster, tmp_path):
    """A run whose job left the queue without the runner's record (killed
    from outside) shows Slurm's own end, not "unfinished": a job past its
    time limit with no warning TIMEOUT ("timed out"), one cancelled by a
    plain scancel CANCELLED, one that exited 3 FAILED with its exit code.
    (Plain jobs stand for the runs' jobs, the runs' records point at them;
    Slurm's answer comes from sacct, on this cluster without an accounting
    database from its job completion log.)"""
    from datetime import datetime, timezone
    env = cluster["env"]

    def sbatch(*args):
        return subprocess.run(["sbatch", "--parsable", "--output=/dev/null", *args], env=env, capture_output=True,
                              text=True, check=True, timeout=60).stdout.strip().split(";")[0]

    def queued():
        out = subprocess.run(["squeue", "--noheader", "--format=%i %T"], env=env, capture_output=True, text=True,
                             timeout=60).stdout
        return dict(line.split() for line in out.splitlines() if line.strip())

    jobs = {"timed": sbatch("--time=1", "--wrap", "sleep 600"), "cancelled": sbatch("--wrap", "sleep 600"),
            "failed": sbatch("--wrap", "exit 3")}
    deadline = time.monotonic() + 60
    while queued().get(jobs["cancelled"]) != "RUNNING" and time.monotonic() < deadline:
        time.sleep(1)
    subprocess.run(["scancel", jobs["cancelled"]], env=env, check=True, timeout=60)
    deadline = time.monotonic() + 240  # the time limit (1 min) and Slurm's look at it (every 30 s or so)
    while set(jobs.values()) & set(queued()) and time.monotonic() < deadline:
        time.sleep(2)
    assert not set(jobs.values()) & set(queued()), queued()
    sweep = _sweep(tmp_path / "ends", paths.CASES / "smoke",
                   "".join(f"[variants.{name}]\nend_time = 1e-3\n" for name in jobs))
    records = sweep.parent / "runs" / "slurm"
    records.mkdir(parents=True)
    for name, job in jobs.items():
        submitted = datetime.now(timezone.utc).isoformat(timespec="seconds")
        (records / f"{name}.json").write_text(json.dumps({"run": name, "jobs": [{"id": job, "submitted": submitted}]}))
    result = _liggfoam(cluster, "batch", sweep, "--status")
    assert result.returncode == 0, result.stderr
    rows = {line.split()[0]: line for line in result.stdout.splitlines()}
    assert re.search(rf"timed\s+timed out\s+job {jobs['timed']}: Slurm TIMEOUT", rows["timed"]), rows
    assert re.search(rf"cancelled\s+cancelled\s+job {jobs['cancelled']}: Slurm CANCELLED", rows["cancelled"]), rows
    assert re.search(rf"failed\s+failed\s+job {jobs['failed']}: Slurm FAILED, exit code 3:0", rows["failed"]), rows
