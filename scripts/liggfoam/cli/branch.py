"""liggfoam branch: a new run from a run's checkpoint."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import echo, parse_assignments, written_into


def add(sub) -> None:
    parser = sub.add_parser("branch", help="a new run from a run's checkpoint, with some inputs changed",
                            description="Starts the run OUT from the complete checkpoint of RUN_DIR at time T with "
                                        "the inputs of --set (and --end-time) changed: OUT gets RUN_DIR's outputs up "
                                        "to the checkpoint, its summary names its parent. The keys the checkpoint "
                                        "fixes (mesh, particles, time steps, ...) are refused, with exit 2 and "
                                        "nothing written.")
    parser.add_argument("run_dir")
    parser.add_argument("--from", dest="at", type=float, required=True, metavar="T",
                        help="the checkpoint's simulated time [s]")
    parser.add_argument("--out", required=True, help="the new run's folder")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="an input changed (repeatable)")
    parser.add_argument("--end-time", type=float, help="the new run's end time [s] (default the parent's)")
    parser.add_argument("--force", action="store_true", help="replace a run in OUT")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..runs.branch import branch
    from ..inputs.case import RunCase
    overrides = parse_assignments(args.set, RunCase)
    if args.end_time is not None:
        overrides["end_time"] = args.end_time
    with written_into(Path(args.out)):
        summary = branch(Path(args.run_dir), args.at, Path(args.out), overrides, force=args.force, echo=echo)
    return 0 if summary["status"] == "complete" else 1
