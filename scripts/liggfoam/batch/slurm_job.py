"""What a Slurm job of a batch runs on its node (see slurm.py):

    python -m liggfoam.batch.slurm_job SWEEP_FILE RUN_NAME

the run, new or resumed from its newest periodic checkpoint (the local
batch's `run_if_needed`, exact: the run is then the uninterrupted run bit
for bit, wherever the time limits cut it), its report once complete, how the job ended in the run's
record, and, when the run stopped cleanly on Slurm's warning before the
time limit, the job that continues it. A run that fails, stops for another
reason, is cancelled or made no progress in a whole job is not resubmitted.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..runs import checkpoints
from ..inputs.case import load_case
from ..base.errors import CaseError
from ..runs.resume import ResumeError, run_if_needed
from . import slurm, sweep as sweeps


def _echo(*args, **kwargs):
    print(*args, **kwargs, flush=True)


def _newest_periodic_step(case, folder: Path) -> int | None:
    """The DEM step of the run's newest periodic checkpoint: where the next
    job continues from (bit for bit the uninterrupted run)."""
    if not (folder / "inputs.json").is_file():
        return None
    newest, _ = checkpoints.newest_complete(folder, set(case.checkpoint_steps()))
    return newest["dem_step"] if newest else None


def end_job(sweep: sweeps.Sweep, name: str, job: str, ended: str, reason: str = "") -> None:
    """Record how this job of the run ended."""
    record = slurm.read_record(sweep, name)
    entry = next((j for j in record["jobs"] if j["id"] == job), None)
    if entry is None:  # a job submitted by hand with the batch's script
        entry = {"id": job}
        record["jobs"].append(entry)
    entry.update(ended=ended, finished=slurm._now(), **({"reason": reason} if reason else {}))
    slurm.write_record(sweep, record)


def run_job(sweep: sweeps.Sweep, name: str, job: str) -> int:
    items = {item.name: item for item in sweep.runs()}
    if name not in items:
        end_job(sweep, name, job, "failed", f"the sweep has no run {name!r} (edited since submission?)")
        return 2
    item = items[name]
    try:
        case = load_case(item.base, item.values)
    except CaseError as error:
        end_job(sweep, name, job, "failed", "; ".join(line.strip() for line in str(error).splitlines()))
        return 2
    before = _newest_periodic_step(case, item.folder)
    try:
        summary = run_if_needed(case, item.folder, echo=_echo, exact=True)
    except (CaseError, ResumeError, FileExistsError, RuntimeError, OSError) as error:
        end_job(sweep, name, job, "failed", str(error).splitlines()[0])
        return 2
    status = "complete" if summary is None else summary["status"]
    if status == "complete":
        from ..analysis import report
        _echo(f"report {report.make_report(item.folder)}")
        end_job(sweep, name, job, "complete")
        return 0
    if status == "stopped" and summary.get("stop_reason") == "SIGTERM":
        after = _newest_periodic_step(case, item.folder)
        if slurm.cancelled(sweep):
            end_job(sweep, name, job, "stopped", "cancelled; resumable from its checkpoint")
        elif after is None or after == before:
            end_job(sweep, name, job, "stopped", "no new periodic checkpoint in this job (a job's time is "
                    "shorter than checkpoint_every takes): not resubmitted")
        else:
            successor = slurm.submit_job(sweep, name, after=job)
            end_job(sweep, name, job, "stopped", f"time limit: continued by job {successor}")
            _echo(f"stopped at the time limit's warning; continued by job {successor}")
        return 1
    messages = summary.get("messages") or [summary.get("stop_reason") or status]
    end_job(sweep, name, job, "failed" if status != "stopped" else "stopped", "; ".join(messages[:3]))
    return 1


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m liggfoam.batch.slurm_job SWEEP_FILE RUN_NAME", file=sys.stderr)
        return 2
    job = os.environ.get("SLURM_JOB_ID", "local")
    try:
        sweep = sweeps.load_sweep(Path(args[0]))
    except CaseError as error:
        # Without a readable sweep there is no record to write: the job log says it.
        print(f"liggfoam batch job {job}: {error}", file=sys.stderr)
        sweep = _sweep_without_checks(Path(args[0]))
        if sweep is not None:
            end_job(sweep, args[1], job, "failed", "; ".join(line.strip() for line in str(error).splitlines()))
        return 2
    try:
        return run_job(sweep, args[1], job)
    except Exception as error:  # a defect: recorded, then the traceback in the job log
        end_job(sweep, args[1], job, "failed", f"{type(error).__name__}: {error}")
        raise


def _sweep_without_checks(path: Path) -> sweeps.Sweep | None:
    """The sweep's folders when its runs' cases no longer pass their checks
    (an input changed after submission), to record the failure there."""
    try:
        return sweeps.load_sweep(path, check_cases=False)
    except CaseError:
        return None


if __name__ == "__main__":
    sys.exit(main())
