"""liggfoam bench: the toolkit's speed against the stock codes."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..base import paths
from ..base.errors import CaseError
from ..bench import dem_steps
from .common import echo, whole_number


def add(sub) -> None:
    parser = sub.add_parser(
        "bench", help="benchmark side by side: stock LIGGGHTS, liggghts-pcdd, pcddFoam, coupled, DPMFoam",
        description="Runs on this machine, interleaved, the same simulated time of case 1 (8230 particles) "
                    "from its initial state and from its riser in full flow (a state the bench makes once in "
                    "OUT/full_flow_state): stock liggghts (contacts), liggghts-pcdd (vdW + PCDD drag, frozen "
                    "gas), pcddFoam alone, the coupled run on both schedules, and (initial state) Debian's "
                    "DPMFoam with a colliding cloud; medians of the repeats, ratios, the targets, the "
                    "exchange's share, bytes per exchange. Writes OUT/results.json and OUT/results.md. "
                    "--dem-only: the DEM variants' ms per step only.")
    parser.add_argument("--steps", type=int, default=2000, help="DEM steps (8 per CFD step)")
    parser.add_argument("--repeats", type=whole_number(1), default=3)
    parser.add_argument("--out", default=str(paths.ROOT / "bench"), help="folder for results.json and results.md")
    parser.add_argument("--no-dpmfoam", action="store_true", help="leave DPMFoam out (it is the slowest)")
    parser.add_argument("--scaling-steps", type=whole_number(0), default=800,
                        help="DEM steps of the scaling runs (2k, 8k, 32k particles on 1 and 2 ranks); 0: none")
    parser.add_argument("--state-time", type=float, default=None,
                        help="simulated time [s] of the full-flow state (default: bench.full_flow.STATE_TIME)")
    parser.add_argument("--dem-only", action="store_true",
                        help="only the DEM variants (stock, liggghts-pcdd with contacts, + vdW, + PCDD drag)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    if args.steps < 8 or args.steps % 8 or args.repeats < 1:
        raise CaseError("--steps must be a positive multiple of 8 (one exchange) and --repeats >= 1")
    if args.dem_only:
        print(dem_steps.format_timings(dem_steps.dem_step_costs(steps=args.steps, repeats=args.repeats)))
        return 0
    from ..bench import suite
    from ..bench import full_flow
    state_time = full_flow.STATE_TIME if args.state_time is None else args.state_time
    if not state_time > 0:
        raise CaseError(f"--state-time must be a positive number of seconds, got {state_time!r}")
    suite.run_suite(Path(args.out), dem_steps=args.steps, repeats=args.repeats, dpmfoam=not args.no_dpmfoam,
                    scaling_steps=args.scaling_steps, state_time=state_time, echo=echo)
    print((Path(args.out) / "results.md").read_text())
    print(f"written: {Path(args.out) / 'results.json'}")
    return 0
