"""Post-processing of a run: every quantity of physics.md 4 from its files.

The analyses are plain functions of arrays (tested on synthetic data with
known answers); :func:`post_run` applies them to a run folder and writes
RUN_DIR/post/summary.json and one CSV per quantity:

    gs.csv                 G_s per window, per slab area and on the 3D-equivalent basis
    radial_profile.csv     time-averaged eps_3D(r) at H and the 4 r^6 correlation
    probes.csv             eps_3D(t) at r = -0.95, -0.05, 0.05, 0.95 at H
    velocity_histogram.csv vertical particle velocity below y = 0.01 m
    clusters.csv           per gas output time: clusters, slugs, dense cells, per half
                           and the feed layer (dense cells touching the lowest cell row)
    cluster_list.csv       every cluster: time, cells, area, extents, centroid, slug
    force_budget.csv       the solids' vertical forces per particle in weights, by the gas
                           porosity at the particle and by the distance from the walls
    inventory.csv          particles in the riser, removed, fed, highest feed place, virtual particles (thermo rows)

Averages are over t > 0.2 s (physics.md 4); a run that did not reach 0.25 s is
averaged over its second half, and summary.json says which.
"""

from __future__ import annotations

import json
import dataclasses
import math
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..base.atomic_files import write_csv as _write_csv, write_text
from ..models import kernels
from ..runs import run_outputs
from . import developing as developing_flow
from . import force_budget
from . import periodic as periodic_flow
from ..inputs.case import STATISTICS_KEYS, RunCase
from ..base.errors import CaseError

# The statistics' definitions are case keys (inputs/case.py: average_from,
# backmixing_height, dense_eps, slug_extent); the study's values:
DENSE_EPS = RunCase.dense_eps          # cluster: connected cells with eps_3D below this
SLUG_EXTENT = RunCase.slug_extent      # slug: a cluster spanning more than this share of D
PROBE_R = (-0.95, -0.05, 0.05, 0.95)
# CSV columns carry their unit in the name (_s, _m, _m_s, _kg_m2s; none: a
# count or a ratio); docs/outputs.md lists them.
HISTOGRAM_COLUMNS = ["vy_low_m_s", "vy_high_m_s", "count", "density_s_m"]
# The tables the pictures and compare read back (with summary.json).
GS_TABLE, PROFILE_TABLE, VELOCITY_TABLE = "gs.csv", "radial_profile.csv", "velocity_histogram.csv"
BUDGET_TABLE = "force_budget.csv"
PERIODIC_DRIVE_TABLE, PERIODIC_SOLIDS_TABLE, PERIODIC_PROFILE_TABLE = (
    "periodic_drive.csv", "periodic_solids.csv", "periodic_profile.csv")
PERIODIC_TABLES = (PERIODIC_DRIVE_TABLE, PERIODIC_SOLIDS_TABLE, PERIODIC_PROFILE_TABLE)
PROBES_TABLE = "probes.csv"


MIN_AVERAGE_SPAN = 0.05   # s: the least time after 0.2 s worth averaging over


def averaging_start(t_end: float, start: float = RunCase.average_from) -> tuple[float, str]:
    """Start of the averaging interval for a run reaching t_end, and how it
    was chosen: t > start (the study's 0.2 s) once the run has gone 0.05 s
    past it, else the run's second half."""
    if t_end >= start + MIN_AVERAGE_SPAN:
        rule = "the study's averaging" if start == RunCase.average_from else "average_from"
        return start, f"t > {start:g} s ({rule}), to {t_end:.4g} s"
    return t_end / 2, (f"second half of a run of {t_end:.4g} s (t > {t_end / 2:.4g} s; it ends before "
                       f"{start + MIN_AVERAGE_SPAN:g} s)")


# --- G_s ---------------------------------------------------------------------

def flux_mean(window_start, window_end, g_s, t_from: float) -> float:
    """Time mean of G_s over windows starting at or after t_from, weighted by
    window length (the last window of a run may be shorter). NaN if none."""
    window_start, window_end, g_s = map(np.asarray, (window_start, window_end, g_s))
    pick = window_start >= t_from - 1e-12
    if not pick.any():
        return math.nan
    length = window_end[pick] - window_start[pick]
    return float(np.sum(g_s[pick] * length) / np.sum(length))


def flux_3d_equivalent(flux: dict, removals: dict, area: float) -> np.ndarray:
    """G_s on the 3D-equivalent basis per flux window (physics.md 4): each
    crossing particle's mass times the pseudo-2D weight of the gas porosity at
    it (kernels.pseudo_2d_weight), over the window's length and the slab's
    cross-section ``area``. A removal at time t belongs to the window with
    start < t <= end (as fix riser/feed counts it). NaN without the record."""
    n = len(flux["window_end"])
    if "cell_eps" not in removals or n == 0:
        return np.full(n, math.nan)
    length = flux["window_end"] - flux["window_start"]
    index = np.searchsorted(flux["window_end"], removals["time"] - 1e-12 * length.max(), side="left")
    inside = index < n
    mass = removals["mass"][inside] * kernels.pseudo_2d_weight(removals["cell_eps"][inside])
    return np.bincount(index[inside], weights=mass, minlength=n) / (length * area)


# --- porosity at H -------------------------------------------------------------

def radial_profile(eps_rows, r, times, t_from: float) -> dict:
    """Time mean of probe rows (times x bins) after t_from: eps(r), eps_bar (the
    cross-sectional mean of equal bins) and the physics.md 4 correlation at r."""
    eps_rows, times = np.asarray(eps_rows, float), np.asarray(times, float)
    pick = times >= t_from - 1e-12
    if not pick.any():
        return {"r": np.asarray(r), "eps": np.full(len(r), np.nan), "eps_bar": math.nan,
                "correlation": np.full(len(r), np.nan), "samples": 0}
    profile = eps_rows[pick].mean(axis=0)
    eps_bar = float(profile.mean())
    return {"r": np.asarray(r), "eps": profile, "eps_bar": eps_bar,
            "correlation": kernels.radial_porosity(np.asarray(r), eps_bar), "samples": int(pick.sum())}


def probe_columns(r, wanted=PROBE_R) -> list[int]:
    """Index of the bin whose centre is each wanted r (the nearest; it must
    lie within half a bin)."""
    r = np.asarray(r, float)
    half = (r[1] - r[0]) / 2 if len(r) > 1 else 1.0
    out = []
    for w in wanted:
        k = int(np.argmin(np.abs(r - w)))
        if abs(r[k] - w) > half + 1e-9:
            raise ValueError(f"no probe bin at r = {w} (bins at {r.tolist()})")
        out.append(k)
    return out


# --- backmixing ----------------------------------------------------------------

def downward_statistics(y, vy, mass, below: float, volume: float) -> dict:
    """Particles with y < below: count, share moving down (vy < 0), and the
    downward and net solids mass flux = sum(m vy) / volume [kg/(m2 s)], the
    volume average of rho_s eps_s v over the region of that volume."""
    y, vy = np.asarray(y, float), np.asarray(vy, float)
    mass = np.broadcast_to(np.asarray(mass, float), y.shape)
    pick = y < below
    n = int(pick.sum())
    down = pick & (vy < 0)
    return {
        "particles": n,
        "fraction_down": float(down.sum() / n) if n else math.nan,
        "downward_flux": float(np.sum(mass[down] * -vy[down]) / volume),
        "net_flux": float(np.sum(mass[pick] * vy[pick]) / volume),
    }


# --- clusters and slugs ----------------------------------------------------------

def find_clusters(eps, dx: float, dy: float, threshold: float = DENSE_EPS,
                  slug_extent: float = SLUG_EXTENT, periodic: bool = False) -> list[dict]:
    """Connected regions (sharing a face) of cells with eps < threshold on an
    (ny, nx) grid. Each: cells, area, width and height (extent of the cells it
    covers), centroid, rows, and slug = width > slug_extent * D. ``periodic``:
    the top row's faces meet the bottom row's (a periodic riser), so a region
    across the seam is one, its rows counted from its lower part upwards."""
    eps = np.asarray(eps, float)
    ny, nx = eps.shape
    labels, count = ndimage.label(eps < threshold)  # 4-connectivity by default
    if periodic and count:
        labels = _joined_across_seam(labels, count)
    out = []
    for k in np.unique(labels[labels > 0]):
        rows, cols = np.nonzero(labels == k)
        if periodic and rows.min() == 0 and rows.max() == ny - 1 and len(np.unique(rows)) < ny:
            # across the seam: the rows above the largest empty gap come first
            present = np.unique(rows)
            gap = int(np.argmax(np.diff(present)))
            rows = np.where(rows > present[gap], rows - ny, rows)
        width = (cols.max() - cols.min() + 1) * dx
        out.append({
            "cells": int(rows.size),
            "area": float(rows.size * dx * dy),
            "width": float(width),
            "height": float((rows.max() - rows.min() + 1) * dy),
            "x_centroid": float((cols.mean() + 0.5) * dx),
            "y_centroid": float(((rows.mean() + 0.5) * dy) % (ny * dy)),
            "row_min": int(rows.min()), "row_max": int(rows.max()),
            "slug": bool(width > slug_extent * nx * dx + 1e-12),
        })
    return out


def _joined_across_seam(labels, count):
    """Labels with the regions that touch across the top-bottom seam made one."""
    parent = np.arange(count + 1)

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b in zip(labels[0], labels[-1]):
        if a and b:
            parent[root(a)] = root(b)
    return np.vectorize(root)(labels) * (labels > 0)


def split_feed_layer(clusters: list[dict], feed_rows: int) -> tuple[list[dict], int]:
    """The clusters clear of the feed zone's lowest ``feed_rows`` cell rows, and
    the cells of the dense regions touching it (the feed layer)."""
    if feed_rows <= 0:
        return clusters, 0
    layer = sum(c["cells"] for c in clusters if c["row_min"] < feed_rows)
    return [c for c in clusters if c["row_min"] >= feed_rows], layer


def cluster_census(clusters: list[dict], height: float) -> dict:
    """Counts for one time: clusters and slugs, overall and by the half of the
    riser holding each cluster's centroid."""
    lower = [c for c in clusters if c["y_centroid"] < height / 2]
    return {
        "clusters": len(clusters),
        "slugs": sum(c["slug"] for c in clusters),
        "dense_cells": sum(c["cells"] for c in clusters),
        "clusters_lower": len(lower),
        "clusters_upper": len(clusters) - len(lower),
        "mean_cluster_cells": float(np.mean([c["cells"] for c in clusters])) if clusters else 0.0,
        "largest_cluster_cells": max((c["cells"] for c in clusters), default=0),
    }


def synchronisation(lower, upper) -> float | None:
    """Pearson correlation of the cluster counts of the two halves over time:
    near 1 when clusters form and break up together. None if undefined (fewer
    than 3 times, or a constant series)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if len(lower) < 3 or lower.std() == 0 or upper.std() == 0:
        return None
    return float(np.corrcoef(lower, upper)[0, 1])


# --- the run ---------------------------------------------------------------------

def _finite_or_none(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def time_mean_fields(case, fields, snapshots, t_from: float) -> dict:
    """Over the averaging interval, on the gas cells (ny, nx): the porosity
    eps_3D and the pressure [Pa] of the gas outputs, the solids' mass-mean
    velocity [m/s] of the particle snapshots (NaN in a cell no particle
    visited), per cell row the weight of the particles above it per riser
    cross-section [Pa], and each gas write's row pressures. (NaN everywhere
    if the interval holds none.)"""
    ny, nx = case.ny, case.nx
    dx, dy = case.width / nx, case.height / ny
    eps_sum, p_sum, n_fields, p_rows = np.zeros((ny, nx)), np.zeros((ny, nx)), 0, []
    for time, folder in fields:
        if time >= t_from - 1e-12:
            cells = run_outputs.read_cells(folder, nx, ny)
            eps_sum += cells.eps
            p_sum += case.rho_gas * cells.p
            p_rows.append(case.rho_gas * cells.p.mean(axis=1))
            n_fields += 1
    mass, px, py = np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx))
    y_edges = np.arange(ny + 1) * dy
    weight, n_snaps = np.zeros(ny), 0
    for step, path in snapshots:
        if step * case.dem_dt < t_from - 1e-12:
            continue
        parts = run_outputs.read_particles(path, case.dem_dt)
        m = case.density * math.pi * (2 * parts["radius"]) ** 3 / 6
        j, i = run_outputs.particle_cells(parts, nx, ny, case.width, case.height)
        np.add.at(mass, (j, i), m)
        np.add.at(px, (j, i), m * parts["vx"])
        np.add.at(py, (j, i), m * parts["vy"])
        # the weight above each row's centre, per area of the riser's cross-section
        above = np.array([m[parts["y"] > y].sum() for y in (y_edges[:-1] + dy / 2)])
        weight += above * case.gravity / (case.width * case.diameter)
        n_snaps += 1
    row_mass, row_momentum = mass.sum(axis=1), py.sum(axis=1)
    row_volume = case.width * dy * case.diameter
    with np.errstate(invalid="ignore", divide="ignore"):
        return {"x": (np.arange(nx) + 0.5) * dx, "y": (np.arange(ny) + 0.5) * dy,
                # per cell row: the solids' mass-mean vertical velocity and their
                # flux through the row (slab basis), sum(m v_y) / (D dy d_p)
                "row_vy": np.where(row_mass > 0, row_momentum / row_mass, np.nan),
                "row_flux": row_momentum / row_volume / n_snaps if n_snaps else np.full(ny, np.nan),
                "eps": eps_sum / n_fields if n_fields else np.full((ny, nx), np.nan),
                "p": p_sum / n_fields if n_fields else np.full((ny, nx), np.nan),
                "vx": np.where(mass > 0, px / mass, np.nan), "vy": np.where(mass > 0, py / mass, np.nan),
                "weight_above": weight / n_snaps if n_snaps else np.full(ny, np.nan),
                # each gas write's pressure per row (its spread: the profiles' noise)
                "p_rows": np.array(p_rows) if p_rows else np.zeros((0, ny))}


def post_run(run_dir: Path, out: Path | None = None, definitions: dict | None = None) -> dict:
    """Every physics.md 4 quantity of a run (finished or still going) to `out`
    (default RUN_DIR/post; another folder for a run one may not write in);
    `definitions`: other values of the statistics' keys than the run's.
    The stages below each write their tables and give their part of
    summary.json."""
    run_dir = Path(run_dir)
    case = _statistics_case(run_outputs.load_inputs(run_dir), definitions)
    out = Path(out) if out is not None else run_dir / "post"
    out.mkdir(parents=True, exist_ok=True)
    run_summary = run_outputs.load_summary(run_dir) or {}

    flux = run_outputs.flux_series(run_dir)
    probes = run_outputs.probe_series(run_dir)
    snapshots = run_outputs.complete_snapshots(run_dir)
    fields = run_outputs.complete_field_times(run_dir)
    reached = max([0.0] + list(flux["window_end"]) + list(probes[0])
                  + [s * case.dem_dt for s, _ in snapshots] + [t for t, _ in fields])
    t_from, how = averaging_start(reached, case.average_from)

    periodic = case.riser == "periodic"
    means = time_mean_fields(case, fields, snapshots, t_from)
    _write_profiles(out, case, means)
    summary = {
        # the run folder's name, not its path: the summary lives in it and
        # may be copied or committed elsewhere (no machine's paths)
        "run": Path(run_dir).resolve().name,
        "case": case.name,
        "run_status": run_summary.get("status", "running or cut short (no summary.json)"),
        "simulated_time_reached": reached,
        "averaging": {"from": t_from, "rule": how},
        "G_s": _outlet_flux(case, run_dir, flux, out, t_from),
        "porosity_at_H": _porosity_at_h(case, probes, out, t_from),
        "backmixing": _backmixing(case, snapshots, out, t_from),
        "clusters": _clusters(case, fields, out, t_from),
        "force_budget": _force_budget(case, snapshots, out, t_from),
        "inventory": _inventory(run_dir, out, t_from),
        # an open riser: where the solids fed at rest stop accelerating
        "developing": None if periodic else _json_ready(developing_flow.developing_flow(
            means["y"], means["row_vy"], means["p"].mean(axis=1), means["weight_above"], means["row_flux"],
            case.height, means["p_rows"])),
        "inputs": {"inlet_velocity": case.inlet_velocity, "hamaker": case.hamaker,
                   "drag": case.drag_choice.liggghts_words(), "n_particles": case.n_particles,
                   "feed_mode": case.feed_mode, "riser": case.riser},
    }
    if periodic:
        developed, tables = periodic_flow.developed_flow(case, run_dir, snapshots, fields, t_from)
        _write_periodic_tables(out, tables, case)
        summary["developed"] = _json_ready(developed)
    write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    return summary


def _statistics_case(case: RunCase, definitions: dict | None) -> RunCase:
    """The run's case with other values of the statistics' keys (checked)."""
    if not definitions:
        return case
    unknown = sorted(set(definitions) - set(STATISTICS_KEYS))
    if unknown:
        raise CaseError(f"--set {unknown[0]}: not a statistics key (these are: {', '.join(STATISTICS_KEYS)})")
    case = dataclasses.replace(case, **definitions)
    problems = [p for p in case.problems() if p.split(":")[0] in STATISTICS_KEYS]
    if problems:
        raise CaseError.listing("--set", problems)
    return case


def _outlet_flux(case, run_dir: Path, flux: dict, out: Path, t_from: float) -> dict:
    """G_s per window (gs.csv) and its mean over the averaging interval, per
    slab area and on the 3D-equivalent basis, against the correlation's."""
    mat = case.material
    g_star = float(kernels.saturated_flux(case.inlet_velocity, mat.diameter, mat.density, case.rho_gas,
                                          case.mu_gas, case.gravity))
    g_mean = flux_mean(flux["window_start"], flux["window_end"], flux["G_s"], t_from)
    g_3d = flux_3d_equivalent(flux, run_outputs.removal_series(run_dir), case.width * case.diameter)
    g_3d_mean = flux_mean(flux["window_start"], flux["window_end"], g_3d, t_from)
    _write_csv(out / GS_TABLE, ["window_start_s", "window_end_s", "particles_removed", "G_s_kg_m2s",
                                "G_s_3d_kg_m2s"],
               zip(flux["window_start"], flux["window_end"], flux["particles_removed"].astype(int), flux["G_s"],
                   g_3d))
    return {"mean": _finite_or_none(g_mean), "correlation_G_s_star": g_star,
            "ratio_to_correlation": _finite_or_none(g_mean / g_star) if g_star else None,
            # the 3D bed's solids flux (physics.md 3.2b, 4): G_s* is a correlation of 3D risers
            "mean_3d": _finite_or_none(g_3d_mean),
            "ratio_3d_to_correlation": _finite_or_none(g_3d_mean / g_star) if g_star else None,
            "windows": int(len(flux["G_s"])), "window_s": case.flux_window}


def _porosity_at_h(case, probes, out: Path, t_from: float) -> dict:
    """The time-mean radial porosity profile at H (radial_profile.csv) and
    the four probes' series (probes.csv), their means and spreads."""
    probe_t, probe_r, probe_eps = probes
    profile = radial_profile(probe_eps, probe_r, probe_t, t_from)
    _write_csv(out / PROFILE_TABLE, ["r_over_R", "eps", "correlation_4r6"],
               zip(profile["r"], profile["eps"], profile["correlation"]))
    found = {}
    if probe_eps.size:
        cols = probe_columns(probe_r)
        _write_csv(out / PROBES_TABLE, ["time_s"] + [f"r={w:g}" for w in PROBE_R],
                   ([t] + list(row) for t, row in zip(probe_t, probe_eps[:, cols])))
        late = probe_t >= t_from
        found = {f"r={w:g}": {"mean": float(probe_eps[late, k].mean()) if late.any() else None,
                              "std": float(probe_eps[late, k].std()) if late.any() else None}
                 for w, k in zip(PROBE_R, cols)}
    return {"height": case.probe_height, "eps_bar": _finite_or_none(profile["eps_bar"]),
            "samples": profile["samples"], "bins": int(len(probe_r)), "probes": found}


def _backmixing(case, snapshots, out: Path, t_from: float) -> dict:
    """The particles moving down below the backmixing height, over the
    snapshots of the averaging interval (velocity_histogram.csv)."""
    below = min(case.backmixing_height, case.height)
    volume = case.width * below * case.diameter
    vys, stats = [], []
    for step, path in snapshots:
        if step * case.dem_dt < t_from - 1e-12:
            continue
        parts = run_outputs.read_particles(path, case.dem_dt)
        mass = case.density * math.pi * (2 * parts["radius"]) ** 3 / 6
        stats.append(downward_statistics(parts["y"], parts["vy"], mass, below, volume))
        vys.append(parts["vy"][parts["y"] < below])
    vy_all = np.concatenate(vys) if vys else np.zeros(0)
    if vy_all.size:
        edges = np.linspace(min(vy_all.min(), -0.01), max(vy_all.max(), 0.01), 61)
        counts, edges = np.histogram(vy_all, edges)
        _write_csv(out / VELOCITY_TABLE, HISTOGRAM_COLUMNS,
                   zip(edges[:-1], edges[1:], counts, counts / (counts.sum() * np.diff(edges))))
    else:
        _write_csv(out / VELOCITY_TABLE, HISTOGRAM_COLUMNS, [])
    return {
        "below_y": below,
        "whole_riser": below >= case.height,  # the riser is lower than backmixing_height
        "snapshots": len(stats),
        "particles_sampled": int(vy_all.size),
        "fraction_down": float(np.mean(vy_all < 0)) if vy_all.size else None,
        "downward_flux": float(np.mean([s["downward_flux"] for s in stats])) if stats else None,
        "net_flux": float(np.mean([s["net_flux"] for s in stats])) if stats else None,
        "mean_vy": float(vy_all.mean()) if vy_all.size else None,
    }


def _force_budget(case, snapshots, out: Path, t_from: float) -> dict | None:
    """What carries the solids (force_budget.csv); None for snapshots
    without the budget's columns."""
    budget = force_budget.solids_force_budget(case, snapshots, t_from)
    if budget:
        _write_csv(out / BUDGET_TABLE, ["group", "class", "share", *force_budget.TERMS],
                   force_budget.budget_rows(budget))
    return budget


def _clusters(case, fields, out: Path, t_from: float) -> dict:
    """Clusters and slugs on every gas output (clusters.csv, cluster_list.csv).
    Dense cells connected to the lowest cell row are the feed layer, not
    clusters: fed particles start there (the lowest free places) at rest."""
    dx, dy = case.width / case.nx, case.height / case.ny
    periodic = case.riser == "periodic"
    feed_rows = 0 if periodic else 1  # a periodic riser has no feed
    census_rows, cluster_rows = [], []
    for time, folder in fields:
        cells = run_outputs.read_cells(folder, case.nx, case.ny)
        found, feed_layer = split_feed_layer(find_clusters(cells.eps, dx, dy, case.dense_eps, case.slug_extent,
                                                           periodic), feed_rows)
        census = cluster_census(found, case.height)
        census["feed_layer_cells"] = feed_layer
        census_rows.append((time, census))
        for k, c in enumerate(found):
            cluster_rows.append([time, k, c["cells"], c["area"], c["width"], c["height"], c["x_centroid"],
                                 c["y_centroid"], int(c["slug"])])
    keys = ["clusters", "slugs", "dense_cells", "clusters_lower", "clusters_upper", "mean_cluster_cells",
            "largest_cluster_cells", "feed_layer_cells"]
    _write_csv(out / "clusters.csv", ["time_s"] + keys, ([t] + [c[k] for k in keys] for t, c in census_rows))
    _write_csv(out / "cluster_list.csv", ["time_s", "cluster", "cells", "area_m2", "width_m", "height_m",
                                          "x_centroid_m", "y_centroid_m", "slug"], cluster_rows)
    late = [c for t, c in census_rows if t >= t_from - 1e-12]

    def late_mean(key, of=lambda c, k: c[k]):
        return float(np.mean([of(c, key) for c in late])) if late else None
    return {
        "dense_eps": case.dense_eps, "slug_extent_of_D": case.slug_extent,
        "feed_zone_rows": feed_rows,
        "feed_layer_note": "dense regions touching the lowest cell row (fed particles start there at rest) "
                           "are not counted as clusters; their cells are the feed_layer_cells column of "
                           "clusters.csv",
        "mean_feed_layer_cells": late_mean("feed_layer_cells"),
        "times": len(census_rows), "times_averaged": len(late),
        "mean_clusters": late_mean("clusters"),
        "mean_slugs": late_mean("slugs"),
        "share_of_times_with_slug": late_mean("slugs", lambda c, k: c[k] > 0),
        "mean_cluster_cells": late_mean("mean_cluster_cells"),
        "synchronisation_lower_upper": synchronisation([c["clusters_lower"] for t, c in census_rows],
                                                       [c["clusters_upper"] for t, c in census_rows]),
        "synchronisation_note": "Pearson correlation of the cluster counts of the lower and upper halves "
                                "over all gas output times (None: fewer than 3 times or a constant count)",
    }


def _write_profiles(out: Path, case, means: dict) -> None:
    """The time-mean fields along the riser (axial_profile.csv) and over its
    cells (solids_map.csv)."""
    _write_csv(out / "axial_profile.csv", ["y_m", "solids_fraction", "p_Pa", "weight_above_Pa", "solids_vy_m_s",
                                            "solids_flux_kg_m2s"],
               zip(means["y"], 1.0 - means["eps"].mean(axis=1), means["p"].mean(axis=1), means["weight_above"],
                   means["row_vy"], means["row_flux"]))
    j, i = np.divmod(np.arange(case.nx * case.ny), case.nx)
    _write_csv(out / "solids_map.csv", ["x_m", "y_m", "solids_fraction", "vx_m_s", "vy_m_s"],
               zip(means["x"][i], means["y"][j], 1.0 - means["eps"].ravel(), means["vx"].ravel(),
                   means["vy"].ravel()))


def _inventory(run_dir: Path, out: Path, t_from: float) -> dict:
    """The particles in the riser over time (inventory.csv): the feed holds
    the count (each particle that leaves is fed back at the lowest free
    place); the virtual particles are the mirror images of the PCDD sums."""
    inv = run_outputs.inventory_series(run_dir)
    columns = ["time", "particles", "removed", "fed", "feed_top", "virtual"]
    _write_csv(out / "inventory.csv", ["time_s", "particles", "removed", "fed", "feed_top_m", "virtual"],
               zip(*(inv[k] for k in columns)))
    late = inv["time"] >= t_from - 1e-12

    def late_stat(key, reduce):
        values = inv[key][late]
        return _finite_or_none(float(reduce(values))) if values.size and not np.isnan(values).all() else None
    return {
        "initial": int(inv["particles"][0]) if len(inv["time"]) else None,
        "mean_in_riser": float(inv["particles"][late].mean()) if late.any() else None,
        "min_in_riser": int(inv["particles"][late].min()) if late.any() else None,
        "final_in_riser": int(inv["particles"][-1]) if len(inv["time"]) else None,
        "highest_feed_place_m": late_stat("feed_top", np.nanmax),
        "virtual_mean": late_stat("virtual", np.nanmean),
        "virtual_max": late_stat("virtual", np.nanmax),
    }


def _json_ready(value):
    """NaN and infinities as None, numpy numbers as Python's, through dicts and lists."""
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return _finite_or_none(float(value))
    if isinstance(value, np.integer):
        return int(value)
    return value


def _write_periodic_tables(out: Path, tables: dict, case) -> None:
    """A periodic run's tables: the drive (every CFD step of the first
    hundred, where the controller settles, then one per progress row), the
    solids' flux, the radial profiles."""
    drive = tables["drive"]
    every = max(1, case.thermo_every // case.interval)
    steps = np.arange(len(drive["time_s"]))
    keep = (steps < 100) | ((steps + 1) % every == 0)
    drive_table, solids_table, profile_table = PERIODIC_TABLES
    _write_csv(out / drive_table, list(drive), zip(*(np.asarray(v)[keep] for v in drive.values())))
    solids = tables["solids"]
    _write_csv(out / solids_table, list(solids), zip(*solids.values()))
    profile = tables["profile"]
    _write_csv(out / profile_table, list(profile), zip(*profile.values()))
