"""liggfoam report: post, the pictures and report.html."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..runs import run_outputs
from .common import statistics, written_into


def add(sub) -> None:
    parser = sub.add_parser(
        "report", help="post-process a run and write RUN_DIR/report.html with its pictures",
        description="Runs 'post', draws the PNG plots and the particle/porosity snapshots (off-screen, "
                    "no display needed) into RUN_DIR/post and ties them together with the inputs and "
                    "numbers in RUN_DIR/report.html; prints its path.")
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="folder for report.html and its post/ (default RUN_DIR)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="another definition of a statistic, as for post")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..analysis import report
    run_outputs.load_inputs(Path(args.run_dir))
    with written_into(Path(args.out or args.run_dir)):
        path = report.make_report(Path(args.run_dir), Path(args.out) if args.out else None, statistics(args.set))
    print(f"report: {path}")
    return 0
