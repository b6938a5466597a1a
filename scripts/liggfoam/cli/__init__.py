"""The ``liggfoam`` command: thin wrappers that parse, call and print, one
module per subcommand (each with add(sub), its parser, and handle(args))."""

from __future__ import annotations

import argparse
import signal
import sys

from .. import __version__
from ..base.errors import CaseError, DiskSpaceError
from . import (gas_case, run, post, report, keys, new, branch, info,
               compare, verify, batch, vectors, bench, view, paths)
from .common import parse_assignments

__all__ = ["build_parser", "main", "parse_assignments"]

#: The subcommands in the order `liggfoam -h` lists them.
SUBCOMMANDS = (gas_case, run, post, report, keys, new, branch, info,
               compare, verify, batch, vectors, bench, view, paths)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="liggfoam",
        description="LIGGGHTS + OpenFOAM CFD-DEM toolkit (PAF voidage, PCDD drag, vdW cohesion).")
    parser.add_argument("--version", action="version", version=f"liggfoam {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in SUBCOMMANDS:
        command.add(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    if argv is None:
        # As the command: a pipe closed by the reader (`liggfoam batch --list
        # | head`) ends it quietly, as for any Unix tool. (Not when called
        # from Python: that process keeps its own signal handling.)
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (CaseError, FileExistsError, FileNotFoundError, DiskSpaceError) as error:
        print(f"liggfoam: error: {error}", file=sys.stderr)
        return 2  # the user's input: a case, a folder, a name
    except RuntimeError as error:
        print(f"liggfoam: error: {error}", file=sys.stderr)
        return 1  # a tool that failed (blockMesh, sbatch, a code's run)
