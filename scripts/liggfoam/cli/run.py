"""liggfoam run: a coupled run, or the continuation of one."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..base.errors import CaseError
from ..inputs.case import load_case
from .common import echo, parse_assignments, whole_number


def add(sub) -> None:
    parser = sub.add_parser(
        "run", help="run a coupled case (LIGGGHTS + pcddFoam over a socket)",
        description="Create the run folder from CASE_DIR/case.toml (LIGGGHTS input, OpenFOAM case, "
                    "initial random packing), start both codes, show progress, write summary.json. "
                    "SIGINT/SIGTERM stop it at the next exchange with a checkpoint (status 'stopped'); "
                    "--resume continues it. Exit status 1 unless the run completed.")
    parser.add_argument("case_dir", nargs="?")
    parser.add_argument("--out", help="run folder (default runs/<case name>)")
    parser.add_argument("--resume", metavar="RUN_DIR",
                        help="continue the stopped, killed or failed run in RUN_DIR from its newest complete "
                             "checkpoint (what it wrote after that is moved to RUN_DIR/superseded-K)")
    parser.add_argument("--dem-ranks", type=whole_number(1))
    parser.add_argument("--cfd-ranks", type=whole_number(1))
    parser.add_argument("--end-time", type=float, help="the end time [s]; with --resume, a later one runs a complete "
                        "or stopped run further (the same bytes as a run made to it at once when the old end is "
                        "one of its periodic checkpoints)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a case.toml value, e.g. --set hamaker=0 (repeatable)")
    parser.add_argument("--force", action="store_true", help="replace a run folder that holds a run")
    parser.add_argument("--if-needed", action="store_true",
                        help="skip if the folder holds a complete run of the same inputs; otherwise set "
                             "what is there aside (NAME.incomplete-K, NAME.other-inputs-K) and run")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    if args.resume:
        if args.case_dir or args.out or args.force or args.if_needed or args.set or args.dem_ranks or args.cfd_ranks:
            raise CaseError("liggfoam run --resume RUN_DIR takes no case and no other option but "
                                      "--end-time (a resumed run keeps the inputs it was made with; liggfoam "
                                      "branch starts a new run from a checkpoint with others)")
        from ..runs.resume import resume
        summary = resume(Path(args.resume), echo=echo, end_time=args.end_time)
        return 0 if summary["status"] == "complete" else 1
    if not args.case_dir:
        raise CaseError("liggfoam run: give CASE_DIR (or --resume RUN_DIR)")
    overrides = {}
    if args.dem_ranks:
        overrides["dem_ranks"] = args.dem_ranks
    if args.cfd_ranks:
        overrides["cfd_ranks"] = args.cfd_ranks
    if args.end_time is not None:
        overrides["end_time"] = args.end_time
    from ..inputs.case import RunCase
    overrides.update(parse_assignments(args.set, RunCase))
    case = load_case(Path(args.case_dir), overrides, overrides_from="the command line")
    for warning in case.warnings():
        print(f"liggfoam: warning: {warning}", file=sys.stderr)
    from ..runs.launch import run
    from ..runs.resume import run_if_needed
    out = Path(args.out) if args.out else Path.cwd() / "runs" / case.name
    if args.if_needed:
        summary = run_if_needed(case, out, echo=echo)
        if summary is None:
            return 0
    else:
        summary = run(case, out, force=args.force, echo=echo)
    return 0 if summary["status"] == "complete" else 1
