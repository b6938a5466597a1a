"""The ``liggfoam`` command: thin wrappers that parse, call and print."""

from __future__ import annotations

import argparse
import contextlib
import errno
import json
import signal
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

from . import __version__
from .base import paths
from .base.errors import CaseError, DiskSpaceError
from .coupling import vectors
from .runs import foam_case, run_files
from .runs.case import load_case
from .bench import dem_steps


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
        if kind in (bool, "bool"):
            # TOML's spelling, and Python's (a batch passes its values on as text)
            words = {"true": True, "false": False}
            if value.lower() in words:
                out[key] = words[value.lower()]
            else:
                errors.append(f"{key}: {value!r} is not true or false")
            continue
        try:
            out[key] = int(value) if kind in (int, "int") else float(value)
        except ValueError:
            errors.append(f"{key}: {value!r} is not a number")
    if errors:
        raise CaseError.listing("--set", errors)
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
    if args.resume:
        if args.case_dir or args.out or args.force or args.if_needed or args.set or args.dem_ranks or args.cfd_ranks:
            raise CaseError("liggfoam run --resume RUN_DIR takes no case and no other option but "
                                      "--end-time (a resumed run keeps the inputs it was made with; liggfoam "
                                      "branch starts a new run from a checkpoint with others)")
        from .runs.resume import resume
        summary = resume(Path(args.resume), echo=_echo, end_time=args.end_time)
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
    from .runs.case import RunCase
    overrides.update(_parse_assignments(args.set, RunCase))
    case = load_case(Path(args.case_dir), overrides, overrides_from="the command line")
    for warning in case.warnings():
        print(f"liggfoam: warning: {warning}", file=sys.stderr)
    from .runs.launch import run
    from .runs.resume import run_if_needed
    out = Path(args.out) if args.out else Path.cwd() / "runs" / case.name
    if args.if_needed:
        summary = run_if_needed(case, out, echo=_echo)
        if summary is None:
            return 0
    else:
        summary = run(case, out, force=args.force, echo=_echo)
    return 0 if summary["status"] == "complete" else 1


def _echo(*args, **kwargs):
    print(*args, **kwargs)
    sys.stdout.flush()


_echo.prints_to_stdout = True  # the launcher may draw its progress bar there


def _post(args: argparse.Namespace) -> int:
    from .analysis import post
    from .runs import vtk_output
    run_dir = Path(args.run_dir)
    run_files.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
    out = Path(args.out) if args.out else run_dir / "post"
    with _written_into(out):
        if not args.out:
            vtk_output.convert_new(run_dir)
        summary = post.post_run(run_dir, out, _statistics(args.set))
    print(_format_post(summary))
    print(f"written: {out}")
    return 0


@contextlib.contextmanager
def _written_into(folder: Path):
    """A folder one may not write in is the user's input: exit 2 saying so."""
    try:
        yield
    except PermissionError as error:
        raise CaseError(f"{error.filename or folder}: no permission to write there "
                                  "(--out writes elsewhere)") from None
    except OSError as error:
        if error.errno != errno.EROFS:
            raise
        raise CaseError(f"{error.filename or folder}: a read-only file system "
                                  "(--out writes elsewhere)") from None


def _statistics(pairs: list[str]) -> dict:
    """--set of post and report: the statistics' keys only."""
    from .runs.case import RunCase
    return _parse_assignments(pairs, RunCase)


def _format_post(s: dict) -> str:
    def f(v, spec=".4g"):
        return "n/a" if v is None else format(v, spec)
    g, por, back, clu = s["G_s"], s["porosity_at_H"], s["backmixing"], s["clusters"]
    return "\n".join([
        f"case {s['case']}: {s['run_status']}, simulated time {f(s['simulated_time_reached'])} s",
        f"averaging: {s['averaging']['rule']}",
        f"G_s mean {f(g['mean'])} kg/(m2 s); correlation G_s* {f(g['correlation_G_s_star'])}",
        f"eps_bar at H = {por['height']} m: {f(por['eps_bar'])} ({por['samples']} probe rows)",
        f"below y = {back['below_y']} m: {f(back['fraction_down'], '.1%')} moving down, "
        f"downward solids flux {f(back['downward_flux'])} kg/(m2 s)",
        f"clusters per output {f(clu['mean_clusters'])}, slugs {f(clu['mean_slugs'])}, "
        f"lower/upper count correlation {f(clu['synchronisation_lower_upper'], '.3f')}",
    ])


def _report(args: argparse.Namespace) -> int:
    from .analysis import report
    run_files.load_inputs(Path(args.run_dir))
    with _written_into(Path(args.out or args.run_dir)):
        path = report.make_report(Path(args.run_dir), Path(args.out) if args.out else None, _statistics(args.set))
    print(f"report: {path}")
    return 0


def _keys(args: argparse.Namespace) -> int:
    from .runs import case_file
    if args.schema:
        sys.stdout.write(case_file.schema_text())
        return 0
    heads = ("key", "goes to", "unit", "default")
    rows = [(k["name"], "+".join(k["goes_to"]), k["unit"], repr(k["default"]), k["meaning"])
            for k in case_file.key_table()]
    widths = [max(len(r[k]) for r in rows + [heads]) for k in range(len(heads))]
    print("  ".join(h.ljust(w) for h, w in zip(heads, widths)) + "  meaning")
    for row in rows:
        print("  ".join(v.ljust(w) for v, w in zip(row[:-1], widths)) + "  " + row[-1])
    print("\n" + _drag_family())
    return 0


def _branch(args: argparse.Namespace) -> int:
    from .runs.branch import branch
    from .runs.case import RunCase
    overrides = _parse_assignments(args.set, RunCase)
    if args.end_time is not None:
        overrides["end_time"] = args.end_time
    with _written_into(Path(args.out)):
        summary = branch(Path(args.run_dir), args.at, Path(args.out), overrides, force=args.force, echo=_echo)
    return 0 if summary["status"] == "complete" else 1


def _new(args: argparse.Namespace) -> int:
    from .runs import case_file
    with _written_into(Path(args.case_dir)):
        path = case_file.write_new_case(Path(args.case_dir), args.source, args.force)
    print(f"case: {path}")
    return 0


def _drag_family() -> str:
    """The drag choices (drag_law x drag_porosity x drag_correction) and their parameters."""
    from .models import drag
    width = max(len(name) for name in (*drag.LAWS, *drag.POROSITIES, *drag.CORRECTIONS))
    lines = ["drag choices (docs/physics.md 3.2a):", "  drag_law:"]
    lines += [f"    {name:<{width}} {law.meaning}" for name, law in drag.LAWS.items()]
    lines += ["  drag_porosity:"] + [f"    {name:<{width}} {meaning}" for name, meaning in drag.POROSITIES.items()]
    lines += ["  drag_correction:"]
    for name, c in drag.CORRECTIONS.items():
        lines.append(f"    {name:<{width}} {c.meaning}")
        lines += [f"      {p.name} [{p.unit}]: {p.meaning}, from {p.case_key}" for p in c.parameters]
    lines += ["  drag_model (older names):"]
    lines += [f"    {name:<14} = drag_law {law}, drag_porosity {porosity}" for name, (law, porosity) in drag.ALIASES.items()]
    return "\n".join(lines)


def _info(args: argparse.Namespace) -> int:
    from .runs.run_info import format_info, run_info
    print(format_info(run_info(Path(args.run_dir))))
    return 0


def _compare(args: argparse.Namespace) -> int:
    from .analysis import compare
    for path in compare.compare([Path(d) for d in args.run_dirs], Path(args.out), force=args.force):
        print(f"written: {path}")
    return 0


def _view(args: argparse.Namespace) -> int:
    from .analysis import paraview_view
    run_dir = Path(args.run_dir)
    run_files.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
    script = paraview_view.write_view(run_dir)
    print(f"written: {script}")
    if args.screenshot:
        extra = ["--screenshot", str(Path(args.screenshot).resolve())]
        if args.time is not None:
            extra += ["--time", repr(args.time)]
        done = paraview_view.run_paraview("pvbatch", script, *extra)
        if done.returncode != 0 or not Path(args.screenshot).is_file():
            raise RuntimeError(f"pvbatch {script} failed (exit {done.returncode}): "
                               + " ".join((done.stderr or done.stdout).split()[-40:]))
        print(f"written: {args.screenshot}")
    if args.open:
        subprocess.Popen(paraview_view.paraview_command("paraview", script), start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        print(f"started: paraview --script={script}")
    return 0


def _verify(args: argparse.Namespace) -> int:
    from .analysis import verification
    run_dir = Path(args.run_dir)
    run_files.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
    if not run_files.run_finished(run_dir):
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


def _batch(args: argparse.Namespace) -> int:
    from .batch import slurm, sweep as sweeps
    slurm_only = [name for name in ("partition", "time", "account", "sbatch_arg", "grace")
                  if getattr(args, name) not in (None, [])]
    alone = [name for name in ("list", "status", "cancel", "wait") if getattr(args, name)]
    if slurm_only and args.scheduler != "slurm":
        raise CaseError(f"--{slurm_only[0].replace('_', '-')}: needs --scheduler slurm")
    if args.scheduler == "slurm" and args.parallel is not None:
        raise CaseError("--parallel: for local batches (Slurm runs what the cluster has room for)")
    if len(alone) > 1:
        raise CaseError(f"--{alone[0]} and --{alone[1]} do not go together")
    if args.scheduler == "slurm" and alone not in ([], ["wait"]):
        raise CaseError(f"--{alone[0]}: give it without --scheduler (it reads the batch's own records)")
    # Following a batch needs its folders, not cases that still pass their checks.
    following = (args.status or args.cancel or args.wait) and args.scheduler != "slurm"
    sweep = sweeps.load_sweep(Path(args.sweep_file), check_cases=not following)
    if args.parallel is not None:
        sweep = sweep.with_parallel(args.parallel)
    if args.list:
        for item in sweep.runs():
            print(f"{item.name}\t{sweeps.state_of(item)}")
        return 0
    if args.status:
        print(slurm.format_statuses(slurm.statuses(sweep)))
        return 0
    if args.cancel:
        if not slurm.cancel(sweep, echo=_echo):
            print("no job of this batch is queued")
        return 0
    if args.scheduler == "slurm":
        options = slurm.SlurmOptions(partition=args.partition, time=args.time, account=args.account,
                                     extra=tuple(args.sbatch_arg),
                                     grace=args.grace if args.grace is not None else 120)
        submitted = slurm.submit(sweep, options, echo=_echo)
        if not args.wait:
            print(f"{len(submitted)} job(s) submitted; follow with: liggfoam batch {args.sweep_file} --status "
                  "(or --wait)")
            return 0
    if args.scheduler == "slurm" or args.wait:
        table = slurm.wait(sweep, echo=_echo)
    else:
        table = sweeps.run_batch(sweep, echo=_echo)
    print(f"batch summary: {table}")
    return 0 if sweeps.all_complete(sweep) else 1


def _whole(minimum: int):
    """An argparse type: a whole number >= minimum (bad values exit 2 with the reason)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be a whole number >= {minimum}, got {value}")
        return value
    return parse


def _bench(args: argparse.Namespace) -> int:
    if args.steps < 8 or args.steps % 8 or args.repeats < 1:
        raise CaseError("--steps must be a positive multiple of 8 (one exchange) and --repeats >= 1")
    if args.dem_only:
        print(dem_steps.format_timings(dem_steps.dem_step_costs(steps=args.steps, repeats=args.repeats)))
        return 0
    from .bench import suite
    suite.run_suite(Path(args.out), dem_steps=args.steps, repeats=args.repeats,
                          dpmfoam=not args.no_dpmfoam, scaling_steps=args.scaling_steps, echo=_echo)
    print((Path(args.out) / "results.md").read_text())
    print(f"written: {Path(args.out) / 'results.json'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="liggfoam",
        description="LIGGGHTS + OpenFOAM CFD-DEM toolkit (PAF voidage, PCDD drag, vdW cohesion).")
    parser.add_argument("--version", action="version", version=f"liggfoam {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    gas = sub.add_parser(
        "gas-case", help="generate (and optionally run) a gas-only pcddFoam case from the template",
        description="Render cases/template/openfoam into CASE_DIR with the given parameters "
                    "(defaults: physics.md's riser and gas), run blockMesh, and with --run pcddFoam. "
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
                    "SIGINT/SIGTERM stop it at the next exchange with a checkpoint (status 'stopped'); "
                    "--resume continues it. Exit status 1 unless the run completed.")
    runp.add_argument("case_dir", nargs="?")
    runp.add_argument("--out", help="run folder (default runs/<case name>)")
    runp.add_argument("--resume", metavar="RUN_DIR",
                      help="continue the stopped, killed or failed run in RUN_DIR from its newest complete "
                           "checkpoint (what it wrote after that is moved to RUN_DIR/superseded-K)")
    runp.add_argument("--dem-ranks", type=_whole(1))
    runp.add_argument("--cfd-ranks", type=_whole(1))
    runp.add_argument("--end-time", type=float, help="the end time [s]; with --resume, a later one runs a complete "
                      "or stopped run further (the same bytes as a run made to it at once when the old end is "
                      "one of its periodic checkpoints)")
    runp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                      help="override a case.toml value, e.g. --set hamaker=0 (repeatable)")
    runp.add_argument("--force", action="store_true", help="replace a run folder that holds a run")
    runp.add_argument("--if-needed", action="store_true",
                      help="skip if the folder holds a complete run of the same inputs; otherwise set "
                           "what is there aside (NAME.incomplete-K, NAME.other-inputs-K) and run")
    runp.set_defaults(handler=_run)

    postp = sub.add_parser(
        "post", help="post-process a run: every physics.md 4 quantity to RUN_DIR/post",
        description="G_s(t) and its mean beside the G_s* correlation, the radial porosity profile at H "
                    "with eps_bar and the 4 r^6 correlation, porosity probes, backmixing below y = 0.01 m, "
                    "clusters and slugs. Writes post/summary.json and CSV files; works on a run still "
                    "going or cut short. Exit 0 on success, 2 if RUN_DIR is not a run.")
    postp.add_argument("run_dir")
    postp.add_argument("--out", help="folder for summary.json and the CSV files (default RUN_DIR/post)")
    postp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="another definition of a statistic: average_from, backmixing_height, dense_eps, "
                            "slug_extent (repeatable; the run's own by default)")
    postp.set_defaults(handler=_post)

    rep = sub.add_parser(
        "report", help="post-process a run and write RUN_DIR/report.html with its pictures",
        description="Runs 'post', draws the PNG plots and the particle/porosity snapshots (off-screen, "
                    "no display needed) into RUN_DIR/post and ties them together with the inputs and "
                    "numbers in RUN_DIR/report.html; prints its path.")
    rep.add_argument("run_dir")
    rep.add_argument("--out", help="folder for report.html and its post/ (default RUN_DIR)")
    rep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="another definition of a statistic, as for post")
    rep.set_defaults(handler=_report)

    keys = sub.add_parser("keys", help="every case key with where it goes, its unit, default and meaning",
                          description="The keys a case.toml (or --set) may give, from the one place their "
                                      "defaults live (scripts/liggfoam/runs/case.py).")
    keys.add_argument("--schema", action="store_true",
                      help="print a JSON Schema of case.toml instead (for editors that check TOML against one)")
    keys.set_defaults(handler=_keys)

    new = sub.add_parser("new", help="write a commented case.toml to start a case from",
                         description="Writes CASE_DIR/case.toml: the keys the source case sets (default: none, "
                                     "the study's case 1), every other key commented out at its default, each "
                                     "with its unit, default and meaning. Refuses to replace a case.toml "
                                     "without --force.")
    new.add_argument("case_dir")
    new.add_argument("--from", dest="source", metavar="CASE",
                     help="a case folder or case.toml, or the name of one of the toolkit's cases (case1, periodic, "
                          "...)")
    new.add_argument("--force", action="store_true", help="replace a case.toml that is there")
    new.set_defaults(handler=_new)

    br = sub.add_parser("branch", help="a new run from a run's checkpoint, with some inputs changed",
                        description="Starts the run OUT from the complete checkpoint of RUN_DIR at time T with "
                                    "the inputs of --set (and --end-time) changed: OUT gets RUN_DIR's outputs up "
                                    "to the checkpoint, its summary names its parent. The keys the checkpoint "
                                    "fixes (mesh, particles, time steps, ...) are refused, with exit 2 and "
                                    "nothing written.")
    br.add_argument("run_dir")
    br.add_argument("--from", dest="at", type=float, required=True, metavar="T",
                    help="the checkpoint's simulated time [s]")
    br.add_argument("--out", required=True, help="the new run's folder")
    br.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="an input changed (repeatable)")
    br.add_argument("--end-time", type=float, help="the new run's end time [s] (default the parent's)")
    br.add_argument("--force", action="store_true", help="replace a run in OUT")
    br.set_defaults(handler=_branch)

    info = sub.add_parser("info", help="what a run folder holds: state, time reached, inputs, how to continue",
                          description="The run's state (running, complete, stopped, failed, unfinished), the "
                                      "simulated time it reached, the inputs not at their defaults, its newest "
                                      "checkpoint and the command that continues it. Writes nothing.")
    info.add_argument("run_dir")
    info.set_defaults(handler=_info)

    cmp_ = sub.add_parser(
        "compare", help="post-processed runs side by side: a table (Markdown, CSV) and overlaid figures",
        description="For each RUN_DIR (post-processed with 'liggfoam post' or 'report'): G_s and G_s / G_s*, "
                    "eps_bar, the wall and core probes, the share moving down below 1 cm, clusters and "
                    "slugs, the inventory and virtual particles, the wall time, and the inputs that differ "
                    "between the runs. Writes OUT/compare.md, OUT/compare.csv and OUT/gs.png, "
                    "radial_profile.png, probes.png, velocity.png (G_s(t), radial profiles with the "
                    "correlation, probe statistics, velocity distributions overlaid); periodic runs give their "
                    "developed flow and periodic_solids.png, periodic_profile.png. Exit 2 if a folder is "
                    "not a post-processed run or OUT holds a comparison (without --force).")
    cmp_.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    cmp_.add_argument("--out", default="compare", help="folder for the table and figures (default ./compare)")
    cmp_.add_argument("--force", action="store_true", help="replace a comparison already in OUT")
    cmp_.set_defaults(handler=_compare)

    ver = sub.add_parser(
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
    from .analysis.verification import KINDS as verification_kinds
    ver.add_argument("kind", choices=verification_kinds)
    ver.add_argument("run_dir")
    ver.add_argument("--out", help="folder for verification.json and .png (default RUN_DIR/post)")
    ver.set_defaults(handler=_verify)

    bat = sub.add_parser(
        "batch", help="run a sweep of cases (skips complete runs, resumes unfinished ones)",
        description="SWEEP_FILE (TOML) names a base case, the values to vary and where the runs go; see "
                    "scripts/examples/sweep_u0_hamaker.toml. Each run is post-processed and reported; the "
                    "batch table is OUT/batch_summary.csv with plots. Exit 0 when every run is complete, "
                    "1 if any failed.")
    bat.add_argument("sweep_file")
    bat.add_argument("--parallel", type=_whole(1), help="runs at a time (overrides the sweep file)")
    bat.add_argument("--list", action="store_true", help="print each run and its state; run nothing")
    bat.add_argument("--scheduler", choices=("local", "slurm"), default="local",
                     help="local (default): run here, --parallel at a time; slurm: one Slurm job per run "
                          "(sbatch), in the sweep's folder on a file system the nodes share")
    bat.add_argument("--partition", help="Slurm partition of the jobs")
    bat.add_argument("--time", help="each job's time limit (sbatch --time: minutes or [D-]HH:MM:SS); a run "
                                    "reaching it stops with a checkpoint and is resubmitted")
    bat.add_argument("--account", help="Slurm account charged")
    bat.add_argument("--sbatch-arg", action="append", default=[], metavar="ARG",
                     help="another sbatch option for every job, e.g. --sbatch-arg=--mem=4G (repeatable)")
    bat.add_argument("--grace", type=_whole(1),
                     help="seconds before the time limit a run is told to stop (default 120)")
    bat.add_argument("--status", action="store_true",
                     help="each run's state (pending, running and its simulated time, stopped, complete, "
                          "failed and why) from the run folders and the scheduler")
    bat.add_argument("--wait", action="store_true",
                     help="follow the batch's jobs until none is queued, then write the batch summary")
    bat.add_argument("--cancel", action="store_true",
                     help="cancel the batch's jobs: running runs stop cleanly with a checkpoint, pending "
                          "jobs go, nothing is resubmitted")
    bat.set_defaults(handler=_batch)

    vec = sub.add_parser(
        "vectors", help="write (or --check) the shared test vectors in coupling/vectors",
        description="Reference inputs and outputs of every physics.md kernel, from liggfoam.models.kernels, "
                    "for C++ tests and in-house kernels. Reproducible bit for bit.")
    vec.add_argument("--out", default=str(vectors.VECTORS_DIR), help="folder to write to")
    vec.add_argument("--check", action="store_true",
                     help="write nothing; exit 1 if a committed file differs from a fresh render")
    vec.set_defaults(handler=_vectors)

    ben = sub.add_parser(
        "bench", help="benchmark side by side: stock LIGGGHTS, liggghts-pcdd, pcddFoam, coupled, DPMFoam",
        description="Runs on this machine, interleaved, the same simulated time of case 1's initial state "
                    "(8230 particles): stock liggghts (contacts), liggghts-pcdd (vdW + PCDD drag, frozen gas), "
                    "pcddFoam alone, the coupled run, and Debian's DPMFoam with a colliding cloud; medians of "
                    "the repeats, ratios, the exchange's share, bytes per exchange. Writes OUT/results.json "
                    "and OUT/results.md. --dem-only: the DEM variants' ms per step only.")
    ben.add_argument("--steps", type=int, default=2000, help="DEM steps (8 per CFD step)")
    ben.add_argument("--repeats", type=_whole(1), default=3)
    ben.add_argument("--out", default=str(paths.ROOT / "bench"), help="folder for results.json and results.md")
    ben.add_argument("--no-dpmfoam", action="store_true", help="leave DPMFoam out (it is the slowest)")
    ben.add_argument("--scaling-steps", type=_whole(0), default=800,
                     help="DEM steps of the scaling runs (2k, 8k, 32k particles on 1 and 2 ranks); 0: none")
    ben.add_argument("--dem-only", action="store_true",
                     help="only the DEM variants (stock, liggghts-pcdd with contacts, + vdW, + PCDD drag)")
    ben.set_defaults(handler=_bench)

    view = sub.add_parser(
        "view", help="a ParaView state of a run: RUN_DIR/view.py (gas and particles on one time axis)",
        description="Writes RUN_DIR/view.py, a ParaView Python state: the gas coloured by its porosity "
                    "(series.xdmf, or cfd/case.foam for a run with text outputs) and the particles as "
                    "spheres of their radius coloured by v_y, on one time axis, seen from the slab's front. "
                    "Open it with 'paraview --script=RUN_DIR/view.py' (--open does), or save a picture "
                    "without a window (--screenshot; under xvfb-run without a display).")
    view.add_argument("run_dir")
    view.add_argument("--open", action="store_true", help="start ParaView on it")
    view.add_argument("--screenshot", metavar="PNG", help="save the view as a picture (pvbatch)")
    view.add_argument("--time", type=float, help="the time of the picture [s] (default the last)")
    view.set_defaults(handler=_view)

    where = sub.add_parser("paths", help="print where the toolkit's executables and templates are")
    where.set_defaults(handler=lambda _args: print(
        f"root            {paths.ROOT}\n"
        f"liggghts-pcdd   {paths.BUILD_BIN / 'liggghts-pcdd'}\n"
        f"pcddFoam        {paths.BUILD_BIN / 'pcddFoam'}\n"
        f"case template   {paths.TEMPLATE_OPENFOAM}\n"
        f"WM_PROJECT_DIR  {paths.OPENFOAM_PROJECT_DIR}") or 0)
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


if __name__ == "__main__":
    sys.exit(main())
