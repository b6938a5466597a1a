"""liggfoam verify: the verification ladder's numbers of a run."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..runs import run_outputs


def add(sub) -> None:
    parser = sub.add_parser(
        "verify", help="the verification ladder's numbers of a run of cases/verification/",
        description="settling: the particle's velocity against the drag law integrated and the Stokes and "
                    "Schiller-Naumann terminal velocities; packed-bed: the pressure gradient inside the bed "
                    "against Ergun with the bed's porosity; fluidization: the pressure drop against the "
                    "velocity, its plateau against the bed's buoyant weight per area and u_mf against Wen & Yu "
                    "and Ergun; riser-momentum: the pressure drop of a riser against its weights, wall friction, momentum "
                    "out and the pseudo-2D pressure-force mismatch; plug: the pressure drop across a plug when it "
                    "first moves, in its buoyant weight per area, against Janssen's bound of the walls' hold. "
                    "Prints the numbers, writes verification.json and verification.png into OUT "
                    "(default RUN_DIR/post).")
    from ..analysis.verification import KINDS as verification_kinds
    parser.add_argument("kind", choices=verification_kinds)
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="folder for verification.json and .png (default RUN_DIR/post)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..analysis import verification
    run_dir = Path(args.run_dir)
    run_outputs.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
    if not run_outputs.run_finished(run_dir):
        raise FileNotFoundError(f"{run_dir}: the run has not finished (no summary.json)")
    try:
        written = verification.verify(args.kind, run_dir, Path(args.out) if args.out else None)
    except (ValueError, KeyError) as problem:
        # the run is there but does not show what the check reads
        print(f"liggfoam verify {args.kind}: {problem}", file=sys.stderr)
        return 1
    result = json.loads(written[0].read_text())
    for key, value in result.items():
        if key != "series":
            print(f"{key}: {value:.6g}" if isinstance(value, float) else f"{key}: {'not measured' if value is None else value}")
    for path in written:
        print(f"written: {path}")
    return 0
