"""liggfoam compare: post-processed runs side by side.

A table of each run's summary numbers (the outlet flux and its ratio to the
correlation, the porosity at H with the wall and core probes, backmixing,
clusters and slugs, the inventory and virtual particles, the wall time)
with the inputs that differ between the runs, as Markdown and CSV, and
overlaid figures of G_s(t), the radial porosity profile (with the
correlation), the probes' means and spreads and the vertical velocity
distribution below 1 cm; for periodic risers the developed flow (the
solids' flux, slip, drive and heterogeneity index) and its flux against
time and radial profiles. Every run must have been post-processed
(`liggfoam post` or `liggfoam report`)."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np

from ..base.atomic_files import write_csv, write_text
from ..runs import run_outputs
from ..base.errors import CaseError
from .post import (GS_TABLE, PERIODIC_PROFILE_TABLE, PERIODIC_SOLIDS_TABLE, PERIODIC_TABLES, PROFILE_TABLE,
                   VELOCITY_TABLE)

# (column, unit, where it is in post/summary.json)
NUMBERS = (
    ("simulated_time", "s", ("simulated_time_reached",)),
    ("averaged_from", "s", ("averaging", "from")),
    ("G_s_mean", "kg/(m2 s)", ("G_s", "mean")),
    ("G_s_star", "kg/(m2 s)", ("G_s", "correlation_G_s_star")),
    ("G_s_over_G_s_star", "", ("G_s", "ratio_to_correlation")),
    ("G_s_3d_mean", "kg/(m2 s)", ("G_s", "mean_3d")),
    ("G_s_3d_over_G_s_star", "", ("G_s", "ratio_3d_to_correlation")),
    ("eps_bar", "", ("porosity_at_H", "eps_bar")),
    ("eps_r-0.95", "", ("porosity_at_H", "probes", "r=-0.95", "mean")),
    ("eps_r-0.05", "", ("porosity_at_H", "probes", "r=-0.05", "mean")),
    ("eps_r+0.05", "", ("porosity_at_H", "probes", "r=0.05", "mean")),
    ("eps_r+0.95", "", ("porosity_at_H", "probes", "r=0.95", "mean")),
    ("fraction_down", "", ("backmixing", "fraction_down")),
    ("downward_flux", "kg/(m2 s)", ("backmixing", "downward_flux")),
    ("mean_clusters", "", ("clusters", "mean_clusters")),
    ("mean_slugs", "", ("clusters", "mean_slugs")),
    ("drag_in_weights", "m g", ("force_budget", "by_porosity", "all", "drag")),
    ("pressure_in_weights", "m g", ("force_budget", "by_porosity", "all", "pressure")),
    ("contacts_in_weights", "m g", ("force_budget", "by_porosity", "all", "contacts_walls_vdw")),
    ("dense_share", "", ("force_budget", "by_porosity", "dense", "share")),
    ("dense_drag_in_weights", "m g", ("force_budget", "by_porosity", "dense", "drag")),
    ("dense_pressure_in_weights", "m g", ("force_budget", "by_porosity", "dense", "pressure")),
    # an open riser's developing flow: where the solids stop accelerating
    ("solids_outlet_vy", "m/s", ("developing", "solids_outlet_vy_m_s")),
    ("height_90_percent_vy", "m", ("developing", "height_90_percent_m")),
    ("height_95_percent_vy", "m", ("developing", "height_95_percent_m")),
    ("developed_pressure_gradient", "Pa/m", ("developing", "developed_pressure_gradient_Pa_m")),
    # a periodic riser's developed flow (docs/physics.md 2a)
    ("developed_G_s_slab", "kg/(m2 s)", ("developed", "G_s_slab")),
    ("developed_ratio_slab", "", ("developed", "ratio_slab_to_correlation")),
    ("developed_G_s_3d", "kg/(m2 s)", ("developed", "G_s_3d")),
    ("developed_ratio_3d", "", ("developed", "ratio_3d_to_correlation")),
    ("solids_mean_vy", "m/s", ("developed", "solids_mean_vy_m_s")),
    ("mean_slip", "m/s", ("developed", "mean_slip_m_s")),
    ("particle_mean_slip", "m/s", ("developed", "particle_mean_slip_m_s")),
    ("gas_mean_porosity", "", ("developed", "gas_mean_porosity")),
    ("drive_over_mixture_weight", "", ("developed", "momentum_balance", "pressure_gradient_over_mixture_weight")),
    ("drive_over_weight_and_walls", "", ("developed", "momentum_balance", "drive_over_weight_and_walls")),
    ("heterogeneity_index", "", ("developed", "heterogeneity", "index_mean_state")),
    ("heterogeneity_own_state", "", ("developed", "heterogeneity", "index_own_state")),
    ("share_moving_down", "", ("developed", "share_moving_down")),
    ("superficial_worst_error", "", ("developed", "superficial_worst_relative_error")),
    ("min_in_riser", "", ("inventory", "min_in_riser")),
    ("virtual_mean", "", ("inventory", "virtual_mean")),
    ("virtual_max", "", ("inventory", "virtual_max")),
)


def _dig(tree: dict, path: tuple[str, ...]):
    for key in path:
        if not isinstance(tree, dict) or key not in tree:
            return None
        tree = tree[key]
    return tree


def post_numbers(post: dict) -> dict:
    """The table's numbers of one post/summary.json (None where absent)."""
    out = {name: _dig(post, path) for name, _, path in NUMBERS}
    wall = [out["eps_r-0.95"], out["eps_r+0.95"]]
    core = [out["eps_r-0.05"], out["eps_r+0.05"]]
    out["eps_wall"] = sum(wall) / 2 if None not in wall else None
    out["eps_core"] = sum(core) / 2 if None not in core else None
    halves = _dig(post, ("developed", "G_s_slab_halves")) or [None, None]
    out["developed_G_s_slab_first_half"], out["developed_G_s_slab_second_half"] = halves
    return out


@dataclasses.dataclass
class ComparedRun:
    folder: Path
    label: str
    inputs: dict
    post: dict
    wall_s: float | None

    @property
    def post_dir(self) -> Path:
        return self.folder / "post"


def load_runs(folders: list[Path]) -> list[ComparedRun]:
    """The runs, labelled by folder name (by path where two names agree)."""
    runs = []
    names = [Path(f).resolve().name for f in folders]
    for folder, name in zip(folders, names):
        folder = Path(folder)
        inputs = dataclasses.asdict(run_outputs.load_inputs(folder))
        post_file = folder / "post" / "summary.json"
        if not post_file.is_file():
            raise FileNotFoundError(f"{folder}: not post-processed (no post/summary.json); "
                                    f"run 'liggfoam post {folder}' first")
        label = name if names.count(name) == 1 else str(folder)
        runs.append(ComparedRun(folder, label, inputs, json.loads(post_file.read_text()),
                                run_outputs.wall_time(folder)))
    return runs


def differing_inputs(runs: list[ComparedRun]) -> list[str]:
    """The input keys whose values are not the same in every run."""
    keys = runs[0].inputs.keys()
    return [k for k in keys if len({json.dumps(r.inputs.get(k)) for r in runs}) > 1]


TABLE_COLUMNS = ("G_s_mean", "G_s_star", "G_s_over_G_s_star", "G_s_3d_mean", "G_s_3d_over_G_s_star", "eps_bar", "eps_wall", "eps_core",
                 "eps_r-0.95", "eps_r-0.05", "eps_r+0.05", "eps_r+0.95", "fraction_down", "downward_flux",
                 "mean_clusters", "mean_slugs", "drag_in_weights", "pressure_in_weights", "contacts_in_weights",
                 "dense_share", "dense_drag_in_weights", "dense_pressure_in_weights", "min_in_riser", "virtual_mean", "virtual_max",
                 "simulated_time", "averaged_from")


# a periodic riser's (no outlet: its flux is the solids' mean momentum)
DEVELOPED_COLUMNS = ("developed_G_s_slab", "developed_ratio_slab", "developed_G_s_3d", "developed_ratio_3d",
                     "developed_G_s_slab_first_half", "developed_G_s_slab_second_half", "solids_mean_vy",
                     "mean_slip", "particle_mean_slip", "gas_mean_porosity", "drive_over_mixture_weight", "drive_over_weight_and_walls",
                     "heterogeneity_index", "heterogeneity_own_state", "share_moving_down", "mean_clusters",
                     "mean_slugs", "superficial_worst_error", "simulated_time", "averaged_from")


def _is_periodic(run: ComparedRun) -> bool:
    return run.post.get("developed") is not None


def table_columns(runs: list[ComparedRun]) -> tuple[str, ...]:
    """An open riser's columns, a periodic riser's, or both for a mix."""
    periodic = [_is_periodic(run) for run in runs]
    if all(periodic):
        return DEVELOPED_COLUMNS
    if any(periodic):
        return TABLE_COLUMNS + tuple(c for c in DEVELOPED_COLUMNS if c not in TABLE_COLUMNS)
    return TABLE_COLUMNS


def table(runs: list[ComparedRun]) -> tuple[list[str], list[list]]:
    inputs = differing_inputs(runs)
    columns = table_columns(runs)
    header = ["run"] + inputs + list(columns) + ["wall_s"]
    rows = []
    for run in runs:
        numbers = post_numbers(run.post)
        rows.append([run.label] + [run.inputs.get(k) for k in inputs] + [numbers[c] for c in columns]
                    + [run.wall_s])
    return header, rows


def _cell(value) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return format(value, ".4g")
    return str(value)


def markdown(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    units = {name: unit for name, unit, _ in NUMBERS if unit}
    notes = ", ".join(f"{name} [{unit}]" for name, unit in units.items() if name in header)
    return ("\n".join(lines) + "\n\nUnits: " + notes + ", wall_s [s]. eps_wall, eps_core: the means of the "
            "probes at r = -0.95 and 0.95, and at -0.05 and 0.05 (porosity at H); wall_s: the wall time of "
            "every leg of the run (a resumed run: summed over its legs).\n")


def keep_tables(run_dir: Path, dest: Path) -> Path:
    """Copies what compare reads of a complete, post-processed run to DEST (a
    record without the run's fields): inputs.json, summary.json, post/summary.json
    and the tables; the legs a resume set aside keep only their status and
    timings (the wall time sums them)."""
    run_dir, dest = Path(run_dir), Path(dest)
    if not (run_dir / "post" / "summary.json").is_file():
        raise FileNotFoundError(f"{run_dir}: not post-processed (no post/summary.json)")
    if (run_outputs.load_summary(run_dir) or {}).get("status") != "complete":
        raise CaseError(f"{run_dir}: not a complete run")
    (dest / "post").mkdir(parents=True, exist_ok=True)
    shutil.copy2(run_dir / "inputs.json", dest)
    for name in ("summary.json", GS_TABLE, PROFILE_TABLE, VELOCITY_TABLE):
        shutil.copy2(run_dir / "post" / name, dest / "post")
    for name in PERIODIC_TABLES:  # a periodic riser's
        if (run_dir / "post" / name).is_file():
            shutil.copy2(run_dir / "post" / name, dest / "post")
    for leg in run_outputs.launch_summary_paths(run_dir):
        kept = json.loads(leg.read_text())
        if leg.parent != run_dir:
            kept = {k: kept[k] for k in ("status", "timings_s") if k in kept}
        target = dest / leg.relative_to(run_dir)
        target.parent.mkdir(parents=True, exist_ok=True)
        write_text(target, json.dumps(kept, indent=1) + "\n")
    return dest


def draw(runs: list[ComparedRun], out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []

    def finish(fig, ax, xlabel, ylabel, title, name):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        if ax.get_legend_handles_labels()[0]:  # a run may have none of a picture's data
            ax.legend(fontsize=7)
        paths.append(_save(plt, fig, out / name))

    def stairs(ax, n, run, file, value, low, high):  # one run's binned series as steps
        table = run_outputs.read_columns(run.post_dir / file)
        if table[value].size:
            ax.stairs(table[value], np.append(table[low], table[high][-1]), color=f"C{n}", baseline=None,
                      label=run.label)

    open_risers = [(n, run) for n, run in enumerate(runs) if not _is_periodic(run)]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for n, run in open_risers:  # a periodic riser has no outlet
        stairs(ax, n, run, GS_TABLE, "G_s_kg_m2s", "window_start_s", "window_end_s")
        numbers = post_numbers(run.post)
        if numbers["G_s_star"] is not None:
            ax.axhline(numbers["G_s_star"], color=f"C{n}", ls=":", lw=0.8)
        # the mean the table gives, over the window it is taken on: the windows
        # scatter by more than the runs differ
        if None not in (numbers["G_s_mean"], numbers["averaged_from"], numbers["simulated_time"]):
            ax.hlines(numbers["G_s_mean"], numbers["averaged_from"], numbers["simulated_time"],
                      color=f"C{n}", lw=2.5)
    if open_risers:
        finish(fig, ax, "t [s]", "G_s [kg/(m² s)]",
               "outlet solids flux per window (thick: its mean; dotted: G_s*)", "gs.png")
    else:
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    for n, run in enumerate(runs):
        prof = run_outputs.read_columns(run.post_dir / PROFILE_TABLE)
        if prof["r_over_R"].size:
            ax.plot(prof["r_over_R"], prof["eps"], "o-", ms=3, color=f"C{n}", label=run.label)
            ax.plot(prof["r_over_R"], prof["correlation_4r6"], "--", lw=0.8, color=f"C{n}")
    finish(fig, ax, "r = (x - D/2)/(D/2)", "eps_3D at H, time mean",
           "radial porosity (dashed: 4 r^6 correlation of each eps_bar)", "radial_profile.png")

    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    probes = ("r=-0.95", "r=-0.05", "r=0.05", "r=0.95")
    width = 0.8 / max(len(runs), 1)
    for n, run in enumerate(runs):
        stats = _dig(run.post, ("porosity_at_H", "probes")) or {}
        means = [_dig(stats, (p, "mean")) for p in probes]
        stds = [_dig(stats, (p, "std")) for p in probes]
        x = np.arange(len(probes)) + (n - (len(runs) - 1) / 2) * width
        ok = [i for i, m in enumerate(means) if m is not None]
        ax.errorbar(x[ok], [means[i] for i in ok], yerr=[stds[i] or 0.0 for i in ok], fmt="o", capsize=3,
                    color=f"C{n}", label=run.label)
    ax.set_xticks(np.arange(len(probes)), probes)
    finish(fig, ax, "probe", "eps_3D at H: mean and standard deviation", "porosity probes", "probes.png")

    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    for n, run in enumerate(runs):
        stairs(ax, n, run, VELOCITY_TABLE, "density_s_m", "vy_low_m_s", "vy_high_m_s")
    ax.axvline(0.0, color="k", lw=0.8)
    finish(fig, ax, "v_y [m/s]", "probability density [s/m]", "vertical particle velocity below y = 1 cm",
           "velocity.png")
    periodic = [(n, run) for n, run in enumerate(runs) if _is_periodic(run)]
    if periodic:
        paths += _draw_developed(plt, periodic, out)
    return paths


def _draw_developed(plt, runs: list[tuple[int, ComparedRun]], out: Path) -> list[Path]:
    """A periodic riser's solids flux against time (thick: its mean over the
    averaging window; dotted: G_s*), and its time-mean radial profiles of
    the gas porosity and the solids' velocity."""
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for n, run in runs:
        solids = run_outputs.read_columns(run.post_dir / PERIODIC_SOLIDS_TABLE)
        ax.plot(solids["time_s"], solids["G_s_slab_kg_m2s"], color=f"C{n}", lw=1.0, label=run.label)
        developed, numbers = run.post["developed"], post_numbers(run.post)
        if numbers["averaged_from"] is not None and numbers["simulated_time"] is not None:
            ax.hlines(developed["G_s_slab"], numbers["averaged_from"], numbers["simulated_time"],
                      color=f"C{n}", lw=2.5)
        ax.axhline(developed["correlation_G_s_star"], color=f"C{n}", ls=":", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="G_s per slab area [kg/(m² s)]",
           title="periodic riser: solids flux (thick: its mean; dotted: G_s*)")
    ax.legend(fontsize=7)
    solids_png = _save(plt, fig, out / "periodic_solids.png")

    fig, (eps, vy) = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for n, run in runs:
        prof = run_outputs.read_columns(run.post_dir / PERIODIC_PROFILE_TABLE)
        eps.plot(prof["r_over_R"], prof["eps"], "o-", ms=3, color=f"C{n}", label=run.label)
        vy.plot(prof["r_over_R"], prof["solids_vy_m_s"], "o-", ms=3, color=f"C{n}", label=run.label)
    eps.set(xlabel="r = (x - D/2)/(D/2)", ylabel="eps_3D, time and period mean", title="gas porosity")
    vy.axhline(0.0, color="k", lw=0.8)
    vy.set(xlabel="r = (x - D/2)/(D/2)", ylabel="v_y [m/s], time and period mean", title="solids' velocity")
    vy.legend(fontsize=7)
    return [solids_png, _save(plt, fig, out / "periodic_profile.png")]


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def compare(folders: list[Path], out: Path, *, force: bool = False) -> list[Path]:
    """Writes OUT/compare.md, OUT/compare.csv and the figures; returns their paths."""
    if len(folders) < 1:
        raise CaseError("compare needs at least one run folder")
    runs = load_runs([Path(f) for f in folders])
    out = Path(out)
    if (out / "compare.csv").exists() and not force:
        raise FileExistsError(f"{out} holds a comparison already; give --force to replace it")
    out.mkdir(parents=True, exist_ok=True)
    header, rows = table(runs)
    written = [write_csv(out / "compare.csv", header, rows, float_format=".10g"),
               write_text(out / "compare.md", "# Runs side by side\n\n" + markdown(header, rows))]
    return written + draw(runs, out)
