"""Sweeps on a Slurm cluster, through Slurm's own tools (sbatch, squeue,
scancel): every run of a sweep is one Slurm job.

One job per run, not a job array: the runs of a sweep may ask for different
cores (their DEM and CFD ranks), and each run goes on through its own chain
of jobs (a job stopped at its time limit submits the next one), which an
array's single script and resource request do not fit.

A job runs the batch job runner (slurm_job.py) of its run on the node that
gets it, in the sweep's folder (a file system the nodes share): the same
`run_if_needed` a local batch's `liggfoam run --if-needed` calls, so a new
run starts, an unfinished one resumes from its checkpoint. Slurm sends the
job SIGTERM `grace` seconds before its time limit (--signal); the run stops
cleanly at its next exchange with a checkpoint and the job submits its
successor, until the run is complete. A run that fails is not resubmitted.

In the sweep's out folder: slurm/NAME.sbatch (the job script, resubmitted
as it is), slurm/NAME.json (the run's jobs: id, how each ended and why, its
successor), slurm/CANCELLED while a cancel holds, logs/NAME.log (the jobs'
output, appended).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from ..base import paths
from ..base.atomic_files import write_text
from ..runs import run_outputs
from ..inputs.case import load_case
from ..runs.code_logs import clock, pace, parse_dem_log
from ..base.errors import CaseError
from . import sweep as sweeps

SLURM_DIR = "slurm"
CANCEL_FILE = "CANCELLED"
QUEUED = ("PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "REQUEUED", "RESIZING", "SUSPENDED")


@dataclass(frozen=True)
class SlurmOptions:
    """What every job of the batch asks Slurm for, beside its cores."""
    partition: str | None = None
    time: str | None = None      # sbatch --time (minutes, or [D-]HH:MM:SS)
    account: str | None = None
    extra: tuple[str, ...] = ()  # further sbatch options, one each
    grace: int = 120             # s before the time limit the run is told to stop

    def problems(self) -> list[str]:
        out = []
        if not (isinstance(self.grace, int) and self.grace >= 1):
            out.append(f"--grace: must be a whole number of seconds >= 1, got {self.grace!r}")
        for arg in self.extra:
            if "\n" in arg or not arg.startswith("-"):
                out.append(f"--sbatch-arg: {arg!r} is not one sbatch option (like --mem=4G)")
        for name in ("partition", "time", "account"):
            value = getattr(self, name)
            if value is not None and (not value or any(c.isspace() for c in value)):
                out.append(f"--{name}: {value!r} is not a Slurm {name}")
        return out


def slurm_tool(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run one of Slurm's commands; a clear error if it is missing or refuses."""
    if shutil.which(args[0]) is None:
        raise RuntimeError(f"{args[0]} not found: this machine has no Slurm client "
                           "(on a workstation: tools/slurm_local.sh up DIR, then export SLURM_CONF)")
    result = subprocess.run(args, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: {result.stderr.strip() or f'exit {result.returncode}'}")
    return result


# -- the records of a run's jobs ----------------------------------------------

def _slurm_dir(sweep: sweeps.Sweep) -> Path:
    return sweep.out / SLURM_DIR


def _record_path(sweep: sweeps.Sweep, name: str) -> Path:
    return _slurm_dir(sweep) / f"{name}.json"


def read_record(sweep: sweeps.Sweep, name: str) -> dict:
    try:
        return json.loads(_record_path(sweep, name).read_text())
    except (OSError, ValueError):
        return {"run": name, "jobs": []}


def write_record(sweep: sweeps.Sweep, record: dict) -> None:
    write_text(_record_path(sweep, record["run"]), json.dumps(record, indent=1) + "\n")


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def cancelled(sweep: sweeps.Sweep) -> bool:
    return (_slurm_dir(sweep) / CANCEL_FILE).exists()


# -- submitting ---------------------------------------------------------------

def job_script(sweep: sweeps.Sweep, item: sweeps.SweepRun, options: SlurmOptions) -> str:
    case = load_case(item.base, item.values)
    lines = ["#!/bin/sh",
             "# A liggfoam batch job: one run of a sweep. Resubmitted as it is when the run stops at",
             "# the time limit; written by liggfoam batch --scheduler slurm.",
             f"#SBATCH --job-name=lf-{item.name}",
             *_tasks(case),
             f"#SBATCH --chdir={sweep.out}",
             f"#SBATCH --output={sweep.out / 'logs' / (item.name + '.log')}",
             "#SBATCH --open-mode=append",
             f"#SBATCH --signal=B:TERM@{options.grace}"]
    for name in ("partition", "time", "account"):
        if getattr(options, name) is not None:
            lines.append(f"#SBATCH --{name}={getattr(options, name)}")
    lines += [f"#SBATCH {arg}" for arg in options.extra]
    # This copy of the package on the node (the file system is shared), and
    # the runner as the batch shell itself, so that Slurm's signal reaches it.
    lines += [f"export PYTHONPATH={shlex.quote(str(paths.ROOT / 'scripts'))}",
              f"exec {shlex.quote(sys.executable)} -m liggfoam.batch.slurm_job "
              f"{shlex.quote(str(sweep.path))} {shlex.quote(item.name)}", ""]
    return "\n".join(lines)


def _tasks(case) -> list[str]:
    """What a run's job asks Slurm for: with srun (mpi_launcher) one task per
    rank of both codes, placed where Slurm has room, across nodes if need
    be; otherwise one task with a core per rank, on one node, for the
    launcher's two mpiruns."""
    ranks = case.dem_ranks + case.cfd_ranks
    if case.mpi_launcher == "srun":
        return [f"#SBATCH --ntasks={ranks}", "#SBATCH --cpus-per-task=1"]
    return ["#SBATCH --ntasks=1", f"#SBATCH --cpus-per-task={ranks}"]


def largest_node_cpus() -> int | None:
    """The most CPUs any node of the cluster has (sinfo), None if unknown."""
    result = slurm_tool("sinfo", "--noheader", "--format=%c", check=False)
    counts = [int(word.rstrip("+")) for word in result.stdout.split() if word.rstrip("+").isdigit()]
    return max(counts) if result.returncode == 0 and counts else None


def submit_job(sweep: sweeps.Sweep, name: str, *, after: str | None = None) -> str:
    """sbatch the run's job script; record the job. Returns its id."""
    script = _slurm_dir(sweep) / f"{name}.sbatch"
    job_id = slurm_tool("sbatch", "--parsable", str(script)).stdout.strip().split(";")[0]
    record = read_record(sweep, name)
    record["jobs"].append({"id": job_id, "submitted": _now(), **({"after": after} if after else {})})
    write_record(sweep, record)
    return job_id


def queue(job_ids: list[str] | None = None) -> dict[str, str]:
    """Job id -> Slurm state of this user's jobs in the queue."""
    result = slurm_tool("squeue", "--noheader", "--user", _user(), "--format=%i %T")
    states = dict(line.split() for line in result.stdout.splitlines() if line.strip())
    return {k: v for k, v in states.items() if job_ids is None or k in job_ids}


#: Slurm's end states of a job that left the queue without the runner's
#: record (killed from outside), as the batch's status names them.
SLURM_ENDS = {"TIMEOUT": "timed out", "OUT_OF_MEMORY": "out of memory", "NODE_FAIL": "node failed",
              "CANCELLED": "cancelled", "FAILED": "failed", "PREEMPTED": "preempted", "BOOT_FAIL": "failed",
              "DEADLINE": "timed out", "COMPLETED": "unfinished"}


def slurm_ends(job_ids: list[str]) -> dict[str, dict]:
    """Slurm's own record of jobs that left the queue, by id: its state
    (TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, CANCELLED, FAILED, ...), exit code
    and reason. From the accounting database (sacct) or, on a cluster that
    keeps none, its job completion log (sacct --completion); {} when
    neither knows the jobs."""
    if not job_ids:
        return {}
    for source in ((), ("--completion",)):
        result = slurm_tool("sacct", *source, "--jobs", ",".join(job_ids), "--noheader", "--parsable2",
                            "--allocations", "--format=JobID,State,ExitCode,Reason", check=False)
        if result.returncode != 0:
            continue  # "Slurm accounting storage is disabled": try the completion log
        ends = {}
        for line in result.stdout.splitlines():
            parts = line.split("|")
            if len(parts) >= 3 and parts[0] in job_ids:
                ends[parts[0]] = {"state": parts[1].split()[0] if parts[1] else "", "exit_code": parts[2],
                                  "reason": parts[3] if len(parts) > 3 and parts[3] not in ("None", "") else ""}
        if ends:
            return ends
    return {}


def _user() -> str:
    import pwd
    return pwd.getpwuid(os.getuid()).pw_name


def submit(sweep: sweeps.Sweep, options: SlurmOptions, *, echo=print) -> dict[str, str]:
    """Submit every run that is neither complete nor queued already; returns
    run name -> job id of those submitted."""
    problems = options.problems()
    if problems:
        raise CaseError("invalid Slurm options:\n  " + "\n  ".join(problems))
    if shutil.which("sbatch") is None:
        slurm_tool("sbatch")  # the error that says what is missing
    node = largest_node_cpus()
    too_big = []
    for item in sweep.runs():
        case = load_case(item.base, item.values)
        ranks = case.dem_ranks + case.cfd_ranks
        if node is not None and case.mpi_launcher != "srun" and ranks > node:
            too_big.append(f"{item.name}: {ranks} ranks, but the largest node has {node} CPUs; "
                           f"mpi_launcher = \"srun\" lets a run span nodes")
    if too_big:
        raise CaseError("runs that fit no node:\n  " + "\n  ".join(too_big))
    for folder in (sweep.out, sweep.out / "logs", _slurm_dir(sweep)):
        folder.mkdir(parents=True, exist_ok=True)
    (_slurm_dir(sweep) / CANCEL_FILE).unlink(missing_ok=True)  # a new submission goes on
    in_queue = queue()
    submitted = {}
    for item in sweep.runs():
        state = sweeps.state_of(item)
        latest = _latest_job(sweep, item.name)
        if state.startswith("complete"):
            echo(f"skip {item.name}: complete")
            continue
        if state == "different":
            raise FileExistsError(f"{item.folder} holds a run of other inputs; move it or change 'out'")
        if latest and latest["id"] in in_queue:
            echo(f"skip {item.name}: job {latest['id']} is {in_queue[latest['id']].lower()}")
            continue
        write_text(_slurm_dir(sweep) / f"{item.name}.sbatch", job_script(sweep, item, options))
        job_id = submit_job(sweep, item.name)
        submitted[item.name] = job_id
        echo(f"submitted {item.name}: job {job_id}"
             + (" (resumes the unfinished run)" if state == "incomplete" else ""))
    return submitted


def _latest_job(sweep: sweeps.Sweep, name: str) -> dict | None:
    jobs = read_record(sweep, name)["jobs"]
    return jobs[-1] if jobs else None


# -- following ----------------------------------------------------------------

@dataclass(frozen=True)
class RunStatus:
    name: str
    state: str    # not submitted, pending, running, stopped, complete, failed, unfinished, or
                  # Slurm's end of a job killed from outside (SLURM_ENDS: timed out, out of memory, ...)
    detail: str   # simulated time, the reason, the job
    job: str | None


def run_status(sweep: sweeps.Sweep, item: sweeps.SweepRun, in_queue: dict[str, str]) -> RunStatus:
    latest = _latest_job(sweep, item.name)
    job = latest["id"] if latest else None
    if job in in_queue:
        slurm_state = in_queue[job]
        if slurm_state == "PENDING":
            return RunStatus(item.name, "pending", f"job {job}", job)
        return RunStatus(item.name, "running", f"job {job}, {_progress(item.folder)}", job)
    summary = run_outputs.load_summary(item.folder) if item.folder.is_dir() else None
    if latest is None:
        if summary and summary.get("status") == "complete":
            return RunStatus(item.name, "complete", "before this batch's jobs", None)
        return RunStatus(item.name, "not submitted", "", None)
    ended = latest.get("ended")
    if ended is None:  # killed from outside: what Slurm says of it
        end = slurm_ends([job]).get(job)
        if end is None:
            return RunStatus(item.name, "unfinished", f"job {job} left the queue without its record and "
                             "Slurm keeps none of it; submit again to resume", job)
        why = f"Slurm {end['state']}, exit code {end['exit_code']}" + (f", {end['reason']}" if end["reason"] else "")
        return RunStatus(item.name, SLURM_ENDS.get(end["state"], "unfinished"),
                         f"job {job}: {why}; submit again to resume", job)
    reason = latest.get("reason", "")
    return RunStatus(item.name, ended, f"job {job}" + (f": {reason}" if reason else ""), job)


def _progress(folder: Path) -> str:
    """t = the simulated time, the DEM steps per second and the ETA (h:mm:ss)
    of a running run, by its LIGGGHTS log."""
    try:
        text = (folder / "dem" / "log.liggghts").read_text(errors="replace")
    except OSError:
        return "starting"
    info = parse_dem_log(text)
    if "time" not in info:
        return "starting"
    going = pace(run_outputs.load_inputs(folder), text)
    return f"t = {info['time']:.4g} s" + (f", {going['dem_steps_per_s']:.0f} DEM steps/s, ETA {clock(going['eta_s'])}"
                                         if going else "")


def statuses(sweep: sweeps.Sweep) -> list[RunStatus]:
    in_queue = queue()
    return [run_status(sweep, item, in_queue) for item in sweep.runs()]


def format_statuses(rows: list[RunStatus]) -> str:
    width = max([len(r.name) for r in rows] + [3])
    return "\n".join(f"{r.name:<{width}}  {r.state:<13}  {r.detail}".rstrip() for r in rows)


def wait(sweep: sweeps.Sweep, *, echo=print, poll: float = 5.0) -> Path:
    """Follow the batch until none of its jobs is queued; then the batch
    table and plots, as a local batch writes them. Returns the table."""
    shown = None
    while True:
        rows = statuses(sweep)
        text = format_statuses(rows)
        if text != shown:
            echo(f"[{datetime.now().strftime('%H:%M:%S')}]\n{text}")
            shown = text
        if not any(r.state in ("pending", "running") for r in rows):
            break
        time.sleep(poll)
    from ..analysis import report
    for item in sweep.runs():
        if sweeps.state_of(item) == "complete, not reported":
            echo(f"report {item.name}: {report.make_report(item.folder)}")
    return sweeps.write_table(sweep)


def cancel(sweep: sweeps.Sweep, *, echo=print) -> list[str]:
    """Stop the batch: no job submits a successor, running runs stop cleanly
    at their next exchange with a checkpoint (resumable), pending jobs go."""
    _slurm_dir(sweep).mkdir(parents=True, exist_ok=True)
    (_slurm_dir(sweep) / CANCEL_FILE).write_text(f"cancelled {_now()}\n")
    in_queue = queue()
    touched = []
    for item in sweep.runs():
        latest = _latest_job(sweep, item.name)
        if not latest or latest["id"] not in in_queue:
            continue
        job = latest["id"]
        if in_queue[job] == "PENDING":
            slurm_tool("scancel", job)
            record = read_record(sweep, item.name)
            record["jobs"][-1].update(ended="stopped", reason="cancelled before it started")
            write_record(sweep, record)
            echo(f"{item.name}: pending job {job} cancelled")
        else:
            # SIGTERM to the batch shell (the runner): the clean stop
            slurm_tool("scancel", "--batch", "--signal=TERM", job)
            echo(f"{item.name}: job {job} asked to stop at its next exchange, with a checkpoint")
        touched.append(job)
    return touched
