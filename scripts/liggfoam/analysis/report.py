"""report.html of a run: the inputs, the run's status and timings, every
physics.md 4 number beside its correlation, and the pictures. Post-processes
first (liggfoam.analysis.post), so ``liggfoam report RUN_DIR`` is all a user runs."""

from __future__ import annotations

import html
import json
from pathlib import Path

from ..base.atomic_files import write_text
from ..runs import run_outputs, vtk_output
from . import pictures, post


def _budget_rows(budget: dict | None) -> list[tuple[str, str]]:
    """The solids' force budget: per porosity class, its share and the mean
    drag, pressure force, contacts (walls, vdW) and net force per particle."""
    if not budget:
        return [("solids' force budget", "none (snapshots without its columns)")]
    rows = []
    for name, v in budget["by_porosity"].items():
        if not v["share"]:
            continue
        rows.append((f"forces on a particle, {name} [m g]: share, drag, -V dp/dy, contacts+walls+vdW, net",
                     ", ".join(_fmt(v[k]) for k in ("share", "drag", "pressure", "contacts_walls_vdw", "net"))))
    return rows


def _developed_rows(developed: dict | None) -> list[tuple[str, str]]:
    """A periodic riser's developed flow (docs/physics.md 2a)."""
    if not developed:
        return []
    balance, index = developed["momentum_balance"], developed["heterogeneity"]
    return [
        ("developed: solids flux per slab area [kg/(m2 s)], / G_s*",
         f"{_fmt(developed['G_s_slab'])}, {_fmt(developed['ratio_slab_to_correlation'])}"),
        ("developed: solids flux, 3D-equivalent [kg/(m2 s)], / G_s*",
         f"{_fmt(developed['G_s_3d'])}, {_fmt(developed['ratio_3d_to_correlation'])}"),
        ("developed: slab flux over the window's halves", ", ".join(_fmt(v) for v in developed["G_s_slab_halves"])),
        ("developed: solids' mean velocity, mean slip, the particles' own slip [m/s]",
         f"{_fmt(developed['solids_mean_vy_m_s'])}, {_fmt(developed['mean_slip_m_s'])}, "
         f"{_fmt(developed.get('particle_mean_slip_m_s'))}"),
        ("developed: driving pressure gradient [Pa/m], / mixture weight",
         f"{_fmt(developed['driving_pressure_gradient_Pa_m'])}, "
         f"{_fmt(balance['pressure_gradient_over_mixture_weight'])}"),
        ("developed: drive / (weights + walls' hold)", balance["drive_over_weight_and_walls"]),
        ("developed: heterogeneity index (mean state, own state)",
         f"{_fmt(index['index_mean_state'])}, {_fmt(index['index_own_state'])}"),
        ("developed: share of particles moving down", developed["share_moving_down"]),
        ("developed: superficial gas velocity [m/s], worst relative error",
         f"{_fmt(developed['superficial_mean_m_s'])}, {_fmt(developed['superficial_worst_relative_error'])}"),
    ]


def _developing_rows(developing: dict | None) -> list[tuple[str, str]]:
    """An open riser: where the solids stop accelerating (analysis/developing.py)."""
    if not developing:
        return []
    return [
        ("solids' outlet velocity [m/s], outlet flux [kg/(m2 s)]",
         f"{_fmt(developing['solids_outlet_vy_m_s'])}, {_fmt(developing['solids_outlet_flux_kg_m2s'])}"),
        ("height where the solids reach 90 %, 95 % of their outlet velocity [m]",
         f"{_fmt(developing['height_90_percent_m'])}, {_fmt(developing['height_95_percent_m'])}"),
        ("developed pressure gradient above it [Pa/m] (standard error), / the particles' weight there",
         f"{_fmt(developing['developed_pressure_gradient_Pa_m'])} "
         f"({_fmt(developing.get('developed_gradient_standard_error_Pa_m'))}), "
         f"{_fmt(developing['developed_gradient_over_weight'])}"),
        ("pressure drop [Pa]: whole riser, beyond the developed gradient; solids' momentum flux out [Pa]",
         f"{_fmt(developing['pressure_drop_Pa'])}, {_fmt(developing['pressure_drop_beyond_developed_gradient_Pa'])}; "
         f"{_fmt(developing['solids_momentum_flux_out_Pa'])}"),
    ]


def _fmt(value) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.5g}"
    return html.escape(str(value))


def _rows(pairs) -> str:
    return "\n".join(f"<tr><th>{html.escape(k)}</th><td>{_fmt(v)}</td></tr>" for k, v in pairs)


#: What each picture shows, under it in the report.
CAPTIONS = {
    "gs": "Outlet solids flux G_s per flux window against time, its mean over the averaging interval, and "
          "the carrying capacity G_s* of the correlation.",
    "radial_profile": "Time-mean porosity across the riser at the probe height (exact PAF in bins), its "
                      "cross-section mean eps_bar, and the 4 r^6 correlation at that eps_bar.",
    "probes": "Porosity at the probe height near the walls (r = -0.95, 0.95) and at the axis (r = -0.05, "
              "0.05): the series, and its running mean.",
    "velocity": "Vertical velocity of the particles below the backmixing height, over the averaged "
                "snapshots: the share moving down is the backmixing.",
    "clusters": "Clusters (connected cells denser than the threshold) in the lower and upper halves of the "
                "riser, and slugs (clusters across most of the riser), at every gas output.",
    "cluster_sizes": "Sizes of the clusters over the averaged gas outputs.",
    "inventory": "Real particles in the riser (the feed holds the count) and the virtual (mirror) particles "
                 "of the PCDD sums, against time.",
    "axial_profile": "Time-mean solids fraction, solids velocity and gas pressure along the riser "
                     "(cross-section means); the velocity's lines mark where the solids reach 90 % and 95 % of "
                     "their outlet velocity; the pressure's dashed line is the weight of the particles above each height per cross-section: the "
                     "pressure drop beyond it is wall friction and the solids' acceleration.",
    "solids_map": "Time-mean solids fraction of every cell, and the particles' time-mean velocity over it "
                  "(red arrows: moving down on average): the core-annulus structure, if any.",
    "snapshots": "The particles (coloured by v_y) and the gas porosity side by side at t = 0 and at times "
                 "spread to the end of the run.",
}


def _exit_words(codes: dict | None) -> str:
    """{'dem': 0, 'cfd': -9} as 'LIGGGHTS: success; pcddFoam: killed by signal 9'."""
    if not codes:
        return "n/a (no summary: the run is going or was killed)"

    def word(code):
        if code is None:
            return "did not exit"
        if code == 0:
            return "success"
        return f"killed by signal {-code}" if code < 0 else f"error (exit status {code})"
    return f"LIGGGHTS: {word(codes.get('dem'))}; pcddFoam: {word(codes.get('cfd'))}"


def _input_rows(inputs: dict) -> list[tuple[str, str]]:
    """The inputs with their units (the case's own field metadata)."""
    from dataclasses import fields

    from ..inputs.case import RunCase
    units = {f.name: f.metadata.get("unit", "") for f in fields(RunCase)}
    return [(f"{k} [{units[k]}]" if units.get(k, "-") not in ("-", "") else k, v) for k, v in sorted(inputs.items())]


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
    run_summary = run_outputs.load_summary(run_dir) or {}
    inputs = json.loads((run_dir / "inputs.json").read_text())
    timings = run_summary.get("timings_s", {})

    g, por, back, clu = summary["G_s"], summary["porosity_at_H"], summary["backmixing"], summary["clusters"]
    results = [
        ("simulated time reached [s]", summary["simulated_time_reached"]),
        ("averaging", summary["averaging"]["rule"]),
        ("G_s mean [kg/(m2 s)]", g["mean"]),
        ("G_s* correlation [kg/(m2 s)]", g["correlation_G_s_star"]),
        ("G_s / G_s*", g["ratio_to_correlation"]),
        ("G_s on the 3D-equivalent basis [kg/(m2 s)]", g.get("mean_3d")),
        ("G_s (3D-equivalent) / G_s*", g.get("ratio_3d_to_correlation")),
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
        *_budget_rows(summary.get("force_budget")),
        *_developed_rows(summary.get("developed")),
        *_developing_rows(summary.get("developing")),
        ("highest place a particle was fed at [m]", summary["inventory"].get("highest_feed_place_m")),
    ]
    probes = [(f"eps at H, {k} (mean, std)", f"{_fmt(v['mean'])} ± {_fmt(v['std'])}")
              for k, v in por["probes"].items()]
    run_rows = [("status", run_summary.get("status", "running or cut short")),
                ("how the codes ended", _exit_words(run_summary.get("exit_status"))),
                ("lambda (PCDD)", run_summary.get("lambda")),
                ("lambda without virtual particles", run_summary.get("lambda_without_virtual")),
                ("wall time [s], every leg of the run", run_outputs.wall_time(run_dir)),
                ("wall time [s], this leg", timings.get("wall")),
                ("of which the DEM's loop [s] (wall)", timings.get("dem_loop")),
                ("of which the DEM waited for the CFD [s] (wall)", timings.get("dem_waiting_for_cfd")),
                ("the CFD's execution [s] (wall, beside the DEM)", timings.get("cfd_execution"))]
    phases = timings.get("phases", {})
    run_rows += [(f"DEM, {k} [s]" if k.startswith("liggghts ") else f"DEM, fix {k} [s]", v)
                 for k, v in phases.get("dem", {}).items()]
    run_rows += [(f"CFD, {k} [s]", v) for k, v in phases.get("cfd", {}).items()]
    figures = "\n".join(f'<figure><img src="{img.relative_to(out)}" alt="{img.stem}">'
                        f"<figcaption><b>{img.name}</b> (also .svg): "
                        f"{html.escape(CAPTIONS.get(img.stem, ''))}</figcaption></figure>" for img in images)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>liggfoam run {html.escape(summary['case'])}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse;margin:1em 0}}
th,td{{border:1px solid #ccc;padding:2px 8px;text-align:left}}th{{background:#f4f4f4;font-weight:normal}}
figure{{display:inline-block;margin:0.5em;vertical-align:top}}img{{max-width:100%}}</style></head><body>
<h1>liggfoam run: {html.escape(summary['case'])}</h1>
<p>Run folder <code>{html.escape(str(run_dir))}</code>. Numbers in <code>post/summary.json</code>, series in
<code>post/*.csv</code>, VTK files for ParaView in <code>vtk/</code> (open <code>particles.pvd</code> and
<code>gas.pvd</code>).</p>
<p>What each number means: the toolkit's <code>docs/physics.md</code> (section 4) and
<code>docs/outputs.md</code>; the study: CFD-DEM Simulation of Slugging and Non-Slugging Fast Fluidization of
Fine Particles in a Micro Riser, Processes 2023, 11(10), 2977.</p>
<h2>Results</h2><table>{_rows(results + probes)}</table>
<h2>Run</h2><table>{_rows(run_rows)}</table>
<h2>Pictures</h2>{figures}
<h2>Inputs</h2><table>{_rows(_input_rows(inputs))}</table>
</body></html>
"""
    return write_text(out / "report.html", page)
