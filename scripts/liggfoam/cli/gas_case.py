"""liggfoam gas-case: a gas-only pcddFoam case from the template."""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

from ..inputs import foam_case
from .common import parse_assignments


def add(sub) -> None:
    parser = sub.add_parser(
        "gas-case", help="generate (and optionally run) a gas-only pcddFoam case from the template",
        description="Render cases/template/openfoam into CASE_DIR with the given parameters "
                    "(defaults: physics.md's riser and gas), run blockMesh, and with --run pcddFoam. "
                    "Parameters: " + ", ".join(f.name for f in fields(foam_case.GasCase)))
    parser.add_argument("case_dir")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a case parameter, e.g. --set inlet_velocity=0.05 (repeatable)")
    parser.add_argument("--run", action="store_true", help="run pcddFoam after meshing")
    parser.add_argument("--force", action="store_true", help="replace CASE_DIR if it is not empty")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    case = foam_case.case_from_mapping(parse_assignments(args.set))
    case_dir = foam_case.write_case(Path(args.case_dir), case, force=args.force)
    print(f"case written: {case_dir}")
    foam_case.mesh_case(case_dir)
    print(f"mesh: {case.nx} x {case.ny} x 1 cells ({case_dir / 'log.blockMesh'})")
    if args.run:
        log = foam_case.run_gas_solver(case_dir)
        print(f"pcddFoam finished: {case.steps} steps, log {log}")
    return 0
