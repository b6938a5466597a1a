"""liggfoam info: what a run folder holds."""

from __future__ import annotations

import argparse
from pathlib import Path


def add(sub) -> None:
    parser = sub.add_parser("info", help="what a run folder holds: state, time reached, inputs, how to continue",
                            description="The run's state (running, complete, stopped, failed, unfinished), the "
                                        "simulated time it reached, the inputs not at their defaults, its newest "
                                        "checkpoint and the command that continues it. Writes nothing.")
    parser.add_argument("run_dir")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..runs.run_status import format_info, run_info
    print(format_info(run_info(Path(args.run_dir))))
    return 0
