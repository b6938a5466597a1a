"""Pictures of a post-processed run (RUN_DIR/post/*.png), no display needed:
matplotlib (Agg) plots of every physics.md 4 quantity, and pyvista off-screen
snapshots of the particles coloured by vertical velocity beside the cell
porosity field."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..runs import run_outputs  # noqa: E402
from .post import GS_TABLE, PROBES_TABLE, PROFILE_TABLE, VELOCITY_TABLE  # noqa: E402

# The same run draws the same SVG bytes (no date, fixed element ids).
matplotlib.rcParams["svg.hashsalt"] = "liggfoam"
_SVG = {"metadata": {"Date": None}}

# VTK's default window wants an X server; EGL renders without one.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def _save(fig, path: Path) -> Path:
    """PNG for the report, and SVG beside it for a paper."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"), **_SVG)
    plt.close(fig)
    return path


def _nothing_to_show(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.35")


def plot_flux(post_dir: Path, summary: dict) -> Path:
    gs = run_outputs.read_columns(post_dir / GS_TABLE)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    if gs["G_s_kg_m2s"].size:
        # no baseline: the line ends at the last window instead of dropping to 0
        ax.stairs(gs["G_s_kg_m2s"], 1e3 * np.append(gs["window_start_s"], gs["window_end_s"][-1]),
                  baseline=None, label="G_s per window")
    else:
        _nothing_to_show(ax, "no flux window closed yet")
    start = summary["averaging"]["from"]
    if summary["G_s"]["mean"] is not None:
        ax.axhline(summary["G_s"]["mean"], color="C1", ls="--",
                   label=f"mean for t > {start:.3g} s: {summary['G_s']['mean']:.3g}")
    ax.axhline(summary["G_s"]["correlation_G_s_star"], color="C2", ls=":",
               label=f"correlation G_s* = {summary['G_s']['correlation_G_s_star']:.3g}")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("G_s [kg/(m² s)]")
    ax.set_title("outlet solids flux")
    ax.legend(fontsize=8)
    return _save(fig, post_dir / "gs.png")


def plot_radial_profile(post_dir: Path, summary: dict) -> Path:
    prof = run_outputs.read_columns(post_dir / PROFILE_TABLE)
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    ax.plot(prof["r_over_R"], prof["eps"], "o-", label="PAF, time mean")
    ax.plot(prof["r_over_R"], prof["correlation_4r6"], "k--",
            label="correlation (4 r^6)")
    eps_bar = summary["porosity_at_H"]["eps_bar"]
    if eps_bar is not None:
        ax.axhline(eps_bar, color="C1", ls=":", label=f"eps_bar = {eps_bar:.4f}")
    ax.set_xlabel("r = (x - D/2)/(D/2)")
    ax.set_ylabel("eps_3D")
    ax.set_title(f"radial porosity at H = {summary['porosity_at_H']['height']:.6g} m")
    ax.legend(fontsize=8)
    return _save(fig, post_dir / "radial_profile.png")


def plot_probes(post_dir: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    path = post_dir / PROBES_TABLE
    title = "porosity probes"
    if path.is_file():
        data = run_outputs.read_columns(path)
        t = data["time_s"]
        # Rows every few tens of us: a 1 ms running mean keeps the plot readable
        # (the raw series is probes.csv).
        window = max(1, int(round(1e-3 / np.median(np.diff(t))))) if t.size > 2 else 1
        smooth = window > 1 and t.size > window
        if smooth:
            title += ": the series, and its 1 ms running mean"
        for n, (name, values) in enumerate((k, v) for k, v in data.items() if k != "time_s"):
            ax.plot(1e3 * t, values, lw=0.5, alpha=0.35 if smooth else 1.0, color=f"C{n}",
                    label=None if smooth else name)
            if smooth:
                kernel = np.ones(window) / window
                ax.plot(1e3 * t[window - 1:], np.convolve(values, kernel, mode="valid"), lw=1.1,
                        color=f"C{n}", label=name)
    else:
        _nothing_to_show(ax, "no probe rows (probe_every = 0)")
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("eps_3D at H")
    ax.set_title(title)
    ax.legend(fontsize=8, ncol=4)
    return _save(fig, post_dir / "probes.png")


def plot_velocity(post_dir: Path, summary: dict) -> Path:
    hist = run_outputs.read_columns(post_dir / VELOCITY_TABLE)
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    if hist["count"].size:
        ax.stairs(hist["density_s_m"], np.append(hist["vy_low_m_s"], hist["vy_high_m_s"][-1]), fill=True,
                  alpha=0.6)
    ax.axvline(0, color="k", lw=0.8)
    back = summary["backmixing"]
    share = back["fraction_down"]
    ax.set_title(f"v_y below y = {back['below_y']:g} m: {share:.1%} moving down" if share is not None
                 else f"v_y below y = {back['below_y']:g} m: no sample")
    ax.set_xlabel("v_y [m/s]")
    ax.set_ylabel("probability density [s/m]")
    return _save(fig, post_dir / "velocity.png")


def plot_clusters(post_dir: Path, summary: dict) -> Path:
    data = run_outputs.read_columns(post_dir / "clusters.csv")
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    clu = summary["clusters"]
    if not data["time_s"].size:
        _nothing_to_show(ax, "no gas output yet")
    elif not (data["clusters"].any() or data["slugs"].any()):
        _nothing_to_show(ax, f"no cluster (eps_3D < {clu['dense_eps']:g}) in any of the {data['time_s'].size} "
                             "gas outputs")
    if data["time_s"].size:
        ax.plot(data["time_s"], data["clusters_lower"], "o-", ms=3, label="clusters, lower half")
        ax.plot(data["time_s"], data["clusters_upper"], "s-", ms=3, label="clusters, upper half")
        ax.bar(data["time_s"], data["slugs"], width=0.4 * np.min(np.diff(data["time_s"])) if data["time_s"].size > 1
               else 1e-3, color="C3", alpha=0.5, label="slugs")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("count")
    ax.set_title(f"clusters (eps_3D < {clu['dense_eps']:g}) and slugs (wider than {clu['slug_extent_of_D']:.3g} D)")
    ax.legend(fontsize=8)
    return _save(fig, post_dir / "clusters.png")


def plot_cluster_sizes(post_dir: Path, summary: dict) -> Path:
    """Distribution of cluster sizes (cells) over the averaged gas outputs."""
    data = run_outputs.read_columns(post_dir / "cluster_list.csv")
    start = summary["averaging"]["from"]
    sizes = data["cells"][data["time_s"] >= start - 1e-12] if data["time_s"].size else np.zeros(0)
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    if sizes.size:
        edges = np.arange(0.5, max(sizes.max(), 1) + 1.5)
        ax.hist(sizes, bins=edges if edges.size < 60 else 40, color="C0", alpha=0.8)
        ax.set_yscale("log")
    else:
        _nothing_to_show(ax, "no cluster in the averaged outputs")
    ax.set_xlabel("cluster size [cells]")
    ax.set_ylabel("clusters")
    ax.set_title(f"cluster sizes, t > {start:.3g} s")
    return _save(fig, post_dir / "cluster_sizes.png")


def plot_inventory(post_dir: Path) -> Path:
    data = run_outputs.read_columns(post_dir / "inventory.csv")
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    if data["time_s"].size:
        ax.plot(data["time_s"], data["particles"], label="real particles in the riser")
        if "virtual" in data and not np.isnan(data["virtual"]).all():
            ax.plot(data["time_s"], data["virtual"], label="virtual (mirror) particles of the PCDD sums")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("particles")
    ax.set_title("inventory")
    ax.legend(fontsize=8)
    return _save(fig, post_dir / "inventory.png")


def snapshot_times(run_dir: Path, count: int = 6) -> list[tuple[float, Path, object]]:
    """t = 0 and ``count`` more times spread evenly to the end, each with a
    particle snapshot and the gas of the same time: (time, particle file,
    cell fields). The gas at t = 0 is its start with the initial packing's
    porosity (vtk_output.initial_gas)."""
    from ..runs import vtk_output

    case = run_outputs.load_inputs(run_dir)
    gas = {round(t / case.cfd_dt): folder for t, folder in run_outputs.complete_field_times(run_dir)}
    first, later = None, []
    for step, path in run_outputs.complete_snapshots(run_dir):
        key = round(step * case.dem_dt / case.cfd_dt)
        if step == 0 and (Path(run_dir) / "cfd" / "0" / "U").is_file():
            first = (0.0, path, None)
        elif key in gas:
            later.append((step * case.dem_dt, path, gas[key]))
    if len(later) > count:
        pick = np.unique(np.linspace(0, len(later) - 1, count).round().astype(int))
        later = [later[k] for k in pick]
    chosen = ([first] if first else []) + later
    return [(t, p, vtk_output.initial_gas(run_dir, case) if folder is None
             else run_outputs.read_cells(folder, case.nx, case.ny)) for t, p, folder in chosen]


def plot_axial_profile(post_dir: Path, summary: dict) -> Path:
    """Time-mean solids fraction, solids velocity and pressure along the
    riser, the velocity with the heights where the solids reach 90 % and
    95 % of their outlet velocity, the pressure beside the weight of the
    particles above each height."""
    data = run_outputs.read_columns(post_dir / "axial_profile.csv")
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(9.6, 4.2), sharey=True)
    y = 1e3 * data["y_m"]
    start = summary["averaging"]["from"]
    if data["y_m"].size and np.isfinite(data["solids_fraction"]).any():
        left.plot(data["solids_fraction"], y, color="C0")
        middle.plot(data["solids_vy_m_s"], y, color="C2")
        developing = summary.get("developing") or {}
        for share, style in (("90", ":"), ("95", "--")):
            height = developing.get(f"height_{share}_percent_m")
            if height is not None:
                middle.axhline(1e3 * height, color="0.4", ls=style, lw=0.9,
                               label=f"{share} % of the outlet's: {1e3 * height:.3g} mm")
        if developing.get("height_90_percent_m") is not None:
            middle.legend(fontsize=7)
        right.plot(data["p_Pa"], y, color="C1", label="gas pressure (outlet: 0)")
        right.plot(data["weight_above_Pa"], y, "k--", lw=0.9, label="weight of the particles above")
        right.legend(fontsize=8)
    else:
        _nothing_to_show(left, "no gas output in the averaging interval")
    left.set_xlabel("solids fraction 1 - eps_3D, cross-section mean")
    left.set_ylabel("y [mm]")
    middle.set_xlabel("solids' v_y [m/s], mass mean per row")
    right.set_xlabel("p [Pa], cross-section mean")
    fig.suptitle(f"along the riser, time mean over t > {start:.3g} s", fontsize=10)
    return _save(fig, post_dir / "axial_profile.png")


def plot_solids_map(post_dir: Path, summary: dict, width: float, height: float) -> Path:
    """Time-mean solids fraction of every cell, and the solids' time-mean
    velocity over it (arrows; every cell a particle visited)."""
    data = run_outputs.read_columns(post_dir / "solids_map.csv")
    xs, ys = np.unique(data["x_m"]), np.unique(data["y_m"])
    nx, ny = xs.size, ys.size
    fig, (left, right) = plt.subplots(1, 2, figsize=(4.6, 8.4), sharey=True)
    extent = (0, 1e3 * width, 0, 1e3 * height)
    start = summary["averaging"]["from"]
    if nx and np.isfinite(data["solids_fraction"]).any():
        solids = data["solids_fraction"].reshape(ny, nx)
        top = max(0.05, float(np.nanmax(solids)))
        image = left.imshow(solids, origin="lower", extent=extent, aspect="equal", cmap="magma_r", vmin=0, vmax=top)
        right.imshow(solids, origin="lower", extent=extent, aspect="equal", cmap="Greys", vmin=0, vmax=2 * top)
        # one arrow per cell column, about 40 rows of them; the fastest is one row long
        vx, vy = data["vx_m_s"].reshape(ny, nx), data["vy_m_s"].reshape(ny, nx)
        every = max(1, ny // 40)
        gx, gy = np.meshgrid(1e3 * xs, 1e3 * ys)
        speed = float(np.nanmax(np.hypot(vx, vy))) or 1.0
        row_mm = 1e3 * height / ny * every
        right.quiver(gx[::every], gy[::every], vx[::every], vy[::every],
                              np.where(vy[::every] < 0, 1.0, 0.0), cmap="coolwarm", clim=(0, 1), angles="xy",
                              scale_units="xy", scale=speed / row_mm, width=0.02, headwidth=3)
        right.set_title(f"solids velocity\n(red: down; longest {speed:.2g} m/s)", fontsize=8)
        fig.colorbar(image, ax=[left, right], location="top", fraction=0.02, pad=0.05, aspect=20,
                     label="solids fraction 1 - eps_3D")
    else:
        _nothing_to_show(left, "no output in the averaging interval")
    left.set_title("solids fraction", fontsize=8)
    for ax in (left, right):
        ax.set_xlabel("x [mm]")
    left.set_ylabel("y [mm]")
    fig.suptitle(f"time mean, t > {start:.3g} s", fontsize=10, y=0.995)
    fig.savefig(post_dir / "solids_map.png", dpi=110)
    fig.savefig(post_dir / "solids_map.svg", **_SVG)
    plt.close(fig)
    return post_dir / "solids_map.png"


def _render_panel(mesh, scalars: str, cmap: str, clim, width: float, height: float, size, point_px=None):
    """One off-screen pyvista picture of the riser, filling the window."""
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=size)
    plotter.set_background("white")
    plotter.add_mesh(pv.Box(bounds=(0, width, 0, height, 0, 0)), style="wireframe", color="black")
    # Flat colours: the cell field is data, not a lit surface.
    kw = {"point_size": point_px, "render_points_as_spheres": True} if point_px else {"lighting": False}
    plotter.add_mesh(mesh, scalars=scalars, cmap=cmap, clim=clim, show_scalar_bar=False, **kw)
    plotter.view_xy()
    plotter.enable_parallel_projection()
    camera = plotter.camera
    camera.focal_point = (width / 2, height / 2, 0)
    camera.position = (width / 2, height / 2, height)
    camera.parallel_scale = height / 2 * 1.01
    image = plotter.screenshot(return_img=True)
    plotter.close()
    return image


def render_snapshots(run_dir: Path, post_dir: Path, count: int = 6, column_px: int = 160) -> Path | None:
    """One figure: at t = 0 and ``count`` times to the end, the particles
    (coloured by v_y) and the porosity field side by side, rendered
    off-screen by pyvista, on axes in mm."""
    import pyvista as pv

    from ..runs import vtk_output

    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    chosen = snapshot_times(run_dir, count)
    if not chosen:
        return None
    aspect = case.height / case.width
    size = (column_px, int(min(max(column_px * aspect, 300), 2400)))
    loaded = [(time, run_outputs.read_particles(ppath, case.dem_dt), cells) for time, ppath, cells in chosen]
    # what the camera sees (_render_panel), in mm: the riser's height and 1 %
    span_y = 1e3 * case.height * 1.01
    span_x = span_y * size[0] / size[1]
    extent = (1e3 * case.width / 2 - span_x / 2, 1e3 * case.width / 2 + span_x / 2,
              1e3 * case.height / 2 - span_y / 2, 1e3 * case.height / 2 + span_y / 2)
    vmax = max(float(np.percentile(np.abs(p["vy"]), 98)) if len(p) else 0.0 for _, p, _ in loaded) or 1.0
    # The column is 'size[1] / aspect' pixels wide at this zoom: a particle is d_p of it.
    # (drawn at least 3 px wide, so that a dilute riser still shows its particles).
    point_px = max(3.0, size[1] / aspect * case.diameter / case.width)
    panel_height = min(11.0, 1.2 * size[1] / size[0])  # a short riser gets a short figure
    fig, axes = plt.subplots(1, 2 * len(loaded), figsize=(1.2 * 2 * len(loaded) + 1.5, panel_height + 1.6),
                             squeeze=False)
    for k, (time, parts, cells) in enumerate(loaded):
        pm = pv.PolyData(np.column_stack([parts["x"], parts["y"], np.zeros(len(parts))]))
        pm["v_y"] = parts["vy"]
        gm = pv.wrap(vtk_output.gas_mesh(cells, case))
        left = _render_panel(pm, "v_y", "coolwarm", (-vmax, vmax), case.width, case.height, size, point_px)
        right = _render_panel(gm, "eps", "viridis", (0.45, 1.0), case.width, case.height, size)
        for n, (ax, image, label) in enumerate(((axes[0, 2 * k], left, "particles"),
                                                 (axes[0, 2 * k + 1], right, "eps"))):
            ax.imshow(image, extent=extent)
            ax.set_xticks([0, round(1e3 * case.width, 2)])
            ax.tick_params(labelsize=6)
            if k or n:
                ax.set_yticklabels([])
            else:
                ax.set_ylabel("y [mm]")
            ax.set_title(f"{label}\n{time * 1e3:.1f} ms", fontsize=8)
    axes[0, 0].set_xlabel("x [mm]", fontsize=7)
    fig.subplots_adjust(bottom=0.16, top=0.92, wspace=0.15)
    for left_edge, mappable, label in (
            (0.12, plt.cm.ScalarMappable(matplotlib.colors.Normalize(-vmax, vmax), "coolwarm"), "particles: v_y [m/s]"),
            (0.56, plt.cm.ScalarMappable(matplotlib.colors.Normalize(0.45, 1.0), "viridis"), "gas: eps_3D")):
        fig.colorbar(mappable, cax=fig.add_axes([left_edge, 0.05, 0.32, 0.015]), orientation="horizontal",
                     label=label)
    path = Path(post_dir) / "snapshots.png"
    fig.savefig(path, dpi=150, bbox_inches="tight")
    fig.savefig(path.with_suffix(".svg"), bbox_inches="tight", **_SVG)
    plt.close(fig)
    return path


def draw_all(run_dir: Path, summary: dict, post_dir: Path | None = None) -> list[Path]:
    """Every picture of a run, into its post folder (or `post_dir`)."""
    post_dir = Path(post_dir) if post_dir is not None else Path(run_dir) / "post"
    case = run_outputs.load_inputs(run_dir)
    out = [plot_flux(post_dir, summary), plot_radial_profile(post_dir, summary), plot_probes(post_dir),
           plot_velocity(post_dir, summary), plot_clusters(post_dir, summary),
           plot_cluster_sizes(post_dir, summary), plot_inventory(post_dir), plot_axial_profile(post_dir, summary),
           plot_solids_map(post_dir, summary, case.width, case.height)]
    snap = render_snapshots(run_dir, post_dir)
    if snap:
        out.append(snap)
    return out
