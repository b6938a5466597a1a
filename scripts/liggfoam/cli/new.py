"""liggfoam new: a commented case.toml to start from."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import written_into


def add(sub) -> None:
    parser = sub.add_parser("new", help="write a commented case.toml to start a case from",
                            description="Writes CASE_DIR/case.toml: the keys the source case sets (default: none, "
                                        "the study's case 1), every other key commented out at its default, each "
                                        "with its unit, default and meaning. Refuses to replace a case.toml "
                                        "without --force.")
    parser.add_argument("case_dir")
    parser.add_argument("--from", dest="source", metavar="CASE",
                        help="a case folder or case.toml, or the name of one of the toolkit's cases (case1, periodic, "
                             "...)")
    parser.add_argument("--force", action="store_true", help="replace a case.toml that is there")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..inputs import case_file
    with written_into(Path(args.case_dir)):
        path = case_file.write_new_case(Path(args.case_dir), args.source, args.force)
    print(f"case: {path}")
    return 0
