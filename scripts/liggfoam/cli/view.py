"""liggfoam view: a ParaView state of a run."""

from __future__ import annotations

import argparse
import subprocess
from pathlib import Path

from ..runs import run_outputs


def add(sub) -> None:
    parser = sub.add_parser(
        "view", help="a ParaView state of a run: RUN_DIR/view.py (gas and particles on one time axis)",
        description="Writes RUN_DIR/view.py, a ParaView Python state: the gas coloured by its porosity "
                    "(series.xdmf, or cfd/case.foam for a run with text outputs) and the particles as "
                    "spheres of their radius coloured by v_y, on one time axis, seen from the slab's front. "
                    "Open it with 'paraview --script=RUN_DIR/view.py' (--open does), or save a picture "
                    "without a window (--screenshot; on a virtual X display, Xvfb, without a display).")
    parser.add_argument("run_dir")
    parser.add_argument("--open", action="store_true", help="start ParaView on it")
    parser.add_argument("--screenshot", metavar="PNG", help="save the view as a picture (pvbatch)")
    parser.add_argument("--time", type=float, help="the time of the picture [s] (default the last)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..analysis import paraview_view
    run_dir = Path(args.run_dir)
    run_outputs.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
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
