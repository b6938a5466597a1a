"""liggfoam compare: post-processed runs side by side."""

from __future__ import annotations

import argparse
from pathlib import Path


def add(sub) -> None:
    parser = sub.add_parser(
        "compare", help="post-processed runs side by side: a table (Markdown, CSV) and overlaid figures",
        description="For each RUN_DIR (post-processed with 'liggfoam post' or 'report'): G_s and G_s / G_s*, "
                    "eps_bar, the wall and core probes, the share moving down below 1 cm, clusters and "
                    "slugs, the inventory and virtual particles, the wall time, and the inputs that differ "
                    "between the runs. Writes OUT/compare.md, OUT/compare.csv and OUT/gs.png, "
                    "radial_profile.png, probes.png, velocity.png (G_s(t), radial profiles with the "
                    "correlation, probe statistics, velocity distributions overlaid); periodic runs give their "
                    "developed flow and periodic_solids.png, periodic_profile.png. Exit 2 if a folder is "
                    "not a post-processed run or OUT holds a comparison (without --force).")
    parser.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    parser.add_argument("--out", default="compare", help="folder for the table and figures (default ./compare)")
    parser.add_argument("--force", action="store_true", help="replace a comparison already in OUT")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..analysis import compare
    for path in compare.compare([Path(d) for d in args.run_dirs], Path(args.out), force=args.force):
        print(f"written: {path}")
    return 0
