"""report.html of a run: the inputs, the run's status and timings, every
physics.md 4 number beside its correlation, and the pictures. Post-processes
first (liggfoam.analysis.post), so ``liggfoam report RUN_DIR`` is all a user runs."""

from __future__ import annotations

import html
import json
from pathlib import Path

from ..base.atomic_files import write_text
from ..runs import run_files, vtk_output
from . import pictures, post


def _fmt(value) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.5g}"
    return html.escape(str(value))


def _rows(pairs) -> str:
    return "\n".join(f"<tr><th>{html.escape(k)}</th><td>{_fmt(v)}</td></tr>" for k, v in pairs)


def make_report(run_dir: Path, out: Path | None = None, definitions: dict | None = None) -> Path:
    """OUT/report.html with OUT/post (default OUT: the run folder, which then
    also gets its ParaView files brought up to date); `definitions`: other
    values of the statistics' keys (post.post_run)."""
    run_dir = Path(run_dir).resolve()
    out = Path(out).resolve() if out is not None else run_dir
    if out == run_dir:
        vtk_output.convert_new(run_dir)
    summary = post.post_run(run_dir, out / "post", definitions)
    images = pictures.draw_all(run_dir, summary, out / "post")
    run_summary = run_files.load_summary(run_dir) or {}
    inputs = json.loads((run_dir / "inputs.json").read_text())
    timings = run_summary.get("timings_s", {})

    g, por, back, clu = summary["G_s"], summary["porosity_at_H"], summary["backmixing"], summary["clusters"]
    results = [
        ("simulated time reached [s]", summary["simulated_time_reached"]),
        ("averaging", summary["averaging"]["rule"]),
        ("G_s mean [kg/(m2 s)]", g["mean"]),
        ("G_s* correlation [kg/(m2 s)]", g["correlation_G_s_star"]),
        ("G_s / G_s*", g["ratio_to_correlation"]),
        (f"eps_bar at H = {por['height']} m", por["eps_bar"]),
        (f"share of particles moving down (y < {back['below_y']} m"
         + (", the whole riser: it is lower than backmixing_height)" if back.get("whole_riser") else ")"),
         back["fraction_down"]),
        ("downward solids flux [kg/(m2 s)]", back["downward_flux"]),
        ("net solids flux [kg/(m2 s)]", back["net_flux"]),
        ("mean clusters per gas output", clu["mean_clusters"]),
        ("mean slugs per gas output", clu["mean_slugs"]),
        ("share of outputs with a slug", clu["share_of_times_with_slug"]),
        ("cluster-count correlation, lower vs upper half", clu["synchronisation_lower_upper"]),
        ("particles in the riser: initial, mean, final", "{}, {}, {}".format(
            *(_fmt(summary["inventory"][k]) for k in ("initial", "mean_in_riser", "final_in_riser")))),
        ("virtual (mirror) particles: mean, max", "{}, {}".format(
            *(_fmt(summary["inventory"].get(k)) for k in ("virtual_mean", "virtual_max")))),
        ("highest place a particle was fed at [m]", summary["inventory"].get("highest_feed_place_m")),
    ]
    probes = [(f"eps at H, {k} (mean, std)", f"{_fmt(v['mean'])} ± {_fmt(v['std'])}")
              for k, v in por["probes"].items()]
    run_rows = [("status", run_summary.get("status", "running or cut short")),
                ("exit status", run_summary.get("exit_status")),
                ("lambda (PCDD)", run_summary.get("lambda")),
                ("lambda without virtual particles", run_summary.get("lambda_without_virtual")),
                ("wall time [s], every leg of the run", run_files.wall_time(run_dir)),
                ("wall time [s], this leg", timings.get("wall")),
                ("DEM loop [s]", timings.get("dem_loop")),
                ("DEM waiting for the CFD [s]", timings.get("dem_waiting_for_cfd")),
                ("CFD execution [s]", timings.get("cfd_execution"))]
    phases = timings.get("phases", {})
    run_rows += [(f"DEM, {k} [s]" if k.startswith("liggghts ") else f"DEM, fix {k} [s]", v)
                 for k, v in phases.get("dem", {}).items()]
    run_rows += [(f"CFD, {k} [s]", v) for k, v in phases.get("cfd", {}).items()]
    figures = "\n".join(f'<figure><img src="{img.relative_to(out)}" alt="{img.stem}">'
                        f"<figcaption>{img.name}</figcaption></figure>" for img in images)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>liggfoam run {html.escape(summary['case'])}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse;margin:1em 0}}
th,td{{border:1px solid #ccc;padding:2px 8px;text-align:left}}th{{background:#f4f4f4;font-weight:normal}}
figure{{display:inline-block;margin:0.5em;vertical-align:top}}img{{max-width:100%}}</style></head><body>
<h1>liggfoam run: {html.escape(summary['case'])}</h1>
<p>Run folder <code>{html.escape(str(run_dir))}</code>. Numbers in <code>post/summary.json</code>, series in
<code>post/*.csv</code>, VTK files for ParaView in <code>vtk/</code> (open <code>particles.pvd</code> and
<code>gas.pvd</code>).</p>
<h2>Results</h2><table>{_rows(results + probes)}</table>
<h2>Run</h2><table>{_rows(run_rows)}</table>
<h2>Pictures</h2>{figures}
<h2>Inputs</h2><table>{_rows(sorted(inputs.items()))}</table>
</body></html>
"""
    return write_text(out / "report.html", page)
