"""liggfoam batch: a sweep of cases, here or on Slurm."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..base.errors import CaseError
from .common import echo, whole_number


def add(sub) -> None:
    parser = sub.add_parser(
        "batch", help="run a sweep of cases (skips complete runs, resumes unfinished ones)",
        description="SWEEP_FILE (TOML) names a base case, the values to vary and where the runs go; see "
                    "scripts/examples/sweep_u0_hamaker.toml. Each run is post-processed and reported; the "
                    "batch table is OUT/batch_summary.csv with plots. Exit 0 when every run is complete, "
                    "1 if any failed.")
    parser.add_argument("sweep_file")
    parser.add_argument("--parallel", type=whole_number(1), help="runs at a time (overrides the sweep file)")
    parser.add_argument("--list", action="store_true", help="print each run and its state; run nothing")
    parser.add_argument("--scheduler", choices=("local", "slurm"), default="local",
                        help="local (default): run here, --parallel at a time; slurm: one Slurm job per run "
                             "(sbatch), in the sweep's folder on a file system the nodes share")
    parser.add_argument("--partition", help="Slurm partition of the jobs")
    parser.add_argument("--time", help="each job's time limit (sbatch --time: minutes or [D-]HH:MM:SS); a run "
                                       "reaching it stops with a checkpoint and is resubmitted")
    parser.add_argument("--account", help="Slurm account charged")
    parser.add_argument("--sbatch-arg", action="append", default=[], metavar="ARG",
                        help="another sbatch option for every job, e.g. --sbatch-arg=--mem=4G (repeatable)")
    parser.add_argument("--grace", type=whole_number(1),
                        help="seconds before the time limit a run is told to stop (default 120)")
    parser.add_argument("--status", action="store_true",
                        help="each run's state (pending, running and its simulated time, stopped, complete, "
                             "failed and why) from the run folders and the scheduler")
    parser.add_argument("--wait", action="store_true",
                        help="follow the batch's jobs until none is queued, then write the batch summary")
    parser.add_argument("--cancel", action="store_true",
                        help="cancel the batch's jobs: running runs stop cleanly with a checkpoint, pending "
                             "jobs go, nothing is resubmitted")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..batch import slurm, sweep as sweeps
    slurm_only = [name for name in ("partition", "time", "account", "sbatch_arg", "grace")
                  if getattr(args, name) not in (None, [])]
    alone = [name for name in ("list", "status", "cancel", "wait") if getattr(args, name)]
    if slurm_only and args.scheduler != "slurm":
        raise CaseError(f"--{slurm_only[0].replace('_', '-')}: needs --scheduler slurm")
    if args.scheduler == "slurm" and args.parallel is not None:
        raise CaseError("--parallel: for local batches (Slurm runs what the cluster has room for)")
    if len(alone) > 1:
        raise CaseError(f"--{alone[0]} and --{alone[1]} do not go together")
    if args.scheduler == "slurm" and alone not in ([], ["wait"]):
        raise CaseError(f"--{alone[0]}: give it without --scheduler (it reads the batch's own records)")
    # Following a batch needs its folders, not cases that still pass their checks.
    following = (args.status or args.cancel or args.wait) and args.scheduler != "slurm"
    sweep = sweeps.load_sweep(Path(args.sweep_file), check_cases=not following)
    if args.parallel is not None:
        sweep = sweep.with_parallel(args.parallel)
    if args.list:
        for item in sweep.runs():
            print(f"{item.name}\t{sweeps.state_of(item)}")
        return 0
    if args.status:
        print(slurm.format_statuses(slurm.statuses(sweep)))
        return 0
    if args.cancel:
        if not slurm.cancel(sweep, echo=echo):
            print("no job of this batch is queued")
        return 0
    if args.scheduler == "slurm":
        options = slurm.SlurmOptions(partition=args.partition, time=args.time, account=args.account,
                                     extra=tuple(args.sbatch_arg),
                                     grace=args.grace if args.grace is not None else 120)
        submitted = slurm.submit(sweep, options, echo=echo)
        if not args.wait:
            print(f"{len(submitted)} job(s) submitted; follow with: liggfoam batch {args.sweep_file} --status "
                  "(or --wait)")
            return 0
    if args.scheduler == "slurm" or args.wait:
        table = slurm.wait(sweep, echo=echo)
    else:
        table = sweeps.run_batch(sweep, echo=echo)
    print(f"batch summary: {table}")
    return 0 if sweeps.all_complete(sweep) else 1
