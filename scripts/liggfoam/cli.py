"""The ``liggfoam`` command: thin wrappers that parse, call and print."""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields
from pathlib import Path

from . import __version__, bench, foam_case, paths, vectors
from .case import load_case


def _parse_assignments(pairs: list[str], schema=foam_case.GasCase) -> dict:
    """'key=value' strings to a mapping typed like the fields of ``schema``
    (unknown keys are passed on as numbers for the case's own check)."""
    types = {f.name: f.type for f in fields(schema)}
    out, errors = {}, []
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            errors.append(f"{pair!r}: expected key=value")
            continue
        kind = types.get(key)
        if kind in (str, "str"):
            out[key] = value
            continue
        try:
            out[key] = int(value) if kind in (int, "int") else float(value)
        except ValueError:
            errors.append(f"{key}: {value!r} is not a number")
    if errors:
        raise foam_case.CaseError("invalid --set values:\n  " + "\n  ".join(errors))
    return out


def _gas_case(args: argparse.Namespace) -> int:
    case = foam_case.case_from_mapping(_parse_assignments(args.set))
    case_dir = foam_case.write_case(Path(args.case_dir), case, force=args.force)
    print(f"case written: {case_dir}")
    foam_case.mesh_case(case_dir)
    print(f"mesh: {case.nx} x {case.ny} x 1 cells ({case_dir / 'log.blockMesh'})")
    if args.run:
        log = foam_case.run_gas_solver(case_dir)
        print(f"pcddFoam finished: {case.steps} steps, log {log}")
    return 0


def _vectors(args: argparse.Namespace) -> int:
    if args.check:
        stale = vectors.stale_vectors(Path(args.out))
        for name in stale:
            print(f"{Path(args.out) / name}: differs from a fresh render")
        print("vectors up to date" if not stale else f"{len(stale)} vector file(s) stale")
        return 1 if stale else 0
    for path in vectors.write_vectors(Path(args.out)):
        print(f"wrote {path}")
    return 0


def _run(args: argparse.Namespace) -> int:
    overrides = {}
    if args.dem_ranks:
        overrides["dem_ranks"] = args.dem_ranks
    if args.cfd_ranks:
        overrides["cfd_ranks"] = args.cfd_ranks
    if args.end_time:
        overrides["end_time"] = args.end_time
    from .case import RunCase
    overrides.update(_parse_assignments(args.set, RunCase))
    case = load_case(Path(args.case_dir), overrides)
    from .launch import run
    out = Path(args.out) if args.out else paths.ROOT / "runs" / case.name
    summary = run(case, out, force=args.force)
    return 0 if summary["status"] == "complete" else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="liggfoam",
        description="LIGGGHTS + OpenFOAM CFD-DEM toolkit (PAF voidage, PCDD drag, vdW cohesion).")
    parser.add_argument("--version", action="version", version=f"liggfoam {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    gas = sub.add_parser(
        "gas-case", help="generate (and optionally run) a gas-only pcddFoam case from the template",
        description="Render cases/template/openfoam into CASE_DIR with the given parameters "
                    "(defaults: SPEC.md's riser and gas), run blockMesh, and with --run pcddFoam. "
                    "Parameters: " + ", ".join(f.name for f in fields(foam_case.GasCase)))
    gas.add_argument("case_dir")
    gas.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="a case parameter, e.g. --set inlet_velocity=0.05 (repeatable)")
    gas.add_argument("--run", action="store_true", help="run pcddFoam after meshing")
    gas.add_argument("--force", action="store_true", help="replace CASE_DIR if it is not empty")
    gas.set_defaults(handler=_gas_case)

    runp = sub.add_parser(
        "run", help="run a coupled case (LIGGGHTS + pcddFoam over a socket)",
        description="Create the run folder from CASE_DIR/case.toml (LIGGGHTS input, OpenFOAM case, "
                    "initial random packing), start both codes, show progress, write summary.json. "
                    "Exit status 1 if either code failed.")
    runp.add_argument("case_dir")
    runp.add_argument("--out", help="run folder (default runs/<case name>)")
    runp.add_argument("--dem-ranks", type=int)
    runp.add_argument("--cfd-ranks", type=int)
    runp.add_argument("--end-time", type=float)
    runp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                      help="override a case.toml value, e.g. --set hamaker=0 (repeatable)")
    runp.add_argument("--force", action="store_true", help="replace a run folder that holds a run")
    runp.set_defaults(handler=_run)

    vec = sub.add_parser(
        "vectors", help="write (or --check) the shared test vectors in coupling/vectors",
        description="Reference inputs and outputs of every SPEC.md kernel, from liggfoam.kernels, "
                    "for C++ tests and in-house kernels. Reproducible bit for bit.")
    vec.add_argument("--out", default=str(vectors.VECTORS_DIR), help="folder to write to")
    vec.add_argument("--check", action="store_true",
                     help="write nothing; exit 1 if a committed file differs from a fresh render")
    vec.set_defaults(handler=_vectors)

    ben = sub.add_parser(
        "bench", help="time the DEM side on case 1's initial state (ms per step, median of repeats)",
        description="Runs, interleaved on this machine: stock liggghts with contacts only, "
                    "liggghts-pcdd with the same input, + van der Waals, + PCDD drag in a frozen "
                    "uniform gas; 8230 particles, one rank. Prints ms/step and the ratio to stock.")
    ben.add_argument("--steps", type=int, default=2000)
    ben.add_argument("--repeats", type=int, default=3)
    ben.set_defaults(handler=lambda a: print(bench.format_timings(
        bench.dem_step_costs(steps=a.steps, repeats=a.repeats))) or 0)

    where = sub.add_parser("paths", help="print where the toolkit's executables and templates are")
    where.set_defaults(handler=lambda _args: print(
        f"root            {paths.ROOT}\n"
        f"liggghts-pcdd   {paths.BUILD_BIN / 'liggghts-pcdd'}\n"
        f"pcddFoam        {paths.BUILD_BIN / 'pcddFoam'}\n"
        f"case template   {paths.TEMPLATE_OPENFOAM}\n"
        f"WM_PROJECT_DIR  {paths.OPENFOAM_PROJECT_DIR}") or 0)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (foam_case.CaseError, FileExistsError, FileNotFoundError, RuntimeError) as error:
        print(f"liggfoam: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
