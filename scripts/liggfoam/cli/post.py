"""liggfoam post: every physics.md 4 quantity of a run."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..runs import run_outputs
from .common import statistics, written_into


def add(sub) -> None:
    parser = sub.add_parser(
        "post", help="post-process a run: every physics.md 4 quantity to RUN_DIR/post",
        description="G_s(t) and its mean beside the G_s* correlation, the radial porosity profile at H "
                    "with eps_bar and the 4 r^6 correlation, porosity probes, backmixing below y = 0.01 m, "
                    "clusters and slugs. Writes post/summary.json and CSV files; works on a run still "
                    "going or cut short. Exit 0 on success, 2 if RUN_DIR is not a run.")
    parser.add_argument("run_dir")
    parser.add_argument("--out", help="folder for summary.json and the CSV files (default RUN_DIR/post)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="another definition of a statistic: average_from, backmixing_height, dense_eps, "
                             "slug_extent (repeatable; the run's own by default)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..analysis import post
    from ..runs import vtk_output
    run_dir = Path(args.run_dir)
    run_outputs.load_inputs(run_dir)  # FileNotFoundError (exit 2) for a folder that is not a run
    out = Path(args.out) if args.out else run_dir / "post"
    with written_into(out):
        if not args.out:
            vtk_output.convert_new(run_dir)
        summary = post.post_run(run_dir, out, statistics(args.set))
    print(_format_post(summary))
    print(f"written: {out}")
    return 0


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
