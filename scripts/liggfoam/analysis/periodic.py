"""A periodic riser's developed flow (physics.md 2, "A developed riser").

With no inlet and no outlet, a periodic riser's solids flux is their mean
momentum over the period, not a count at an outlet; what holds them back
is read from the momentum balance of the whole period, and what its
clusters do to the drag from the heterogeneity index. The pieces are plain
functions of arrays; :func:`developed_flow` applies them to a run folder.

    drive series       pcddFoam's meanFlowDrive line of every CFD step: the
                       gas's superficial velocity from the face fluxes, the
                       driving pressure gradient dp/dy [Pa/m], the walls'
                       force on the gas [N]
    solids flux        N m <v_y> / (D L d_p) on the slab basis; each
                       particle's mass times the pseudo-2D weight of the gas
                       porosity at it on the 3D-equivalent one
    momentum balance   the drive on gas and particles, -dp/dy (eps V + N V_p),
                       against both phases' weight and the walls' hold on
                       each, per slab volume
    heterogeneity      the mean drag on the solids over the homogeneous law
                       at the mean state (the porosity a homogeneous
                       suspension of the inventory gives the law, the slip
                       u0 / eps_bar - <v_y> of each particle snapshot, at
                       the instant of its drag), and over the law at each
                       particle's own porosity and slip (the uncorrected
                       law: 1 without a correction, the correction's mean
                       factor with one)
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..base import foam_io
from ..models import drag, kernels
from ..runs import run_outputs

#: The columns of the drive's state in pcddFoam's table of gas steps.
DRIVE_COLUMNS = ("superficial", "cells", "predicted", "target", "dpdy", "wall_force_gas")


def drive_series(cfd_dir: Path) -> dict[str, np.ndarray]:
    """The drive's state at every gas step of a run (its cfd folder; the
    table's rows, foam_io.read_gas_steps), in time order; empty columns if
    the run has no drive."""
    steps = foam_io.read_gas_steps(cfd_dir)
    empty = np.zeros(0)
    if not all(name in steps for name in DRIVE_COLUMNS):
        return {"time": empty, **{name: empty for name in DRIVE_COLUMNS}}
    return {"time": steps["time"], **{name: steps[name] for name in DRIVE_COLUMNS}}


def settling_steps(superficial, target, tolerance: float = 0.005) -> int | None:
    """CFD steps until the superficial velocity stays within `tolerance`
    (relative) of its target for good; None if it never does."""
    superficial, target = np.asarray(superficial, float), np.asarray(target, float)
    off = np.abs(superficial - target) > tolerance * np.abs(target)
    if off[-1:].any() or not len(off):
        return None
    return int(np.nonzero(off)[0][-1] + 1) if off.any() else 0


def homogeneous_porosity(choice: drag.DragChoice, solid_fraction_2d: float, eps_min: float) -> float:
    """The porosity the drag law sees in a homogeneous suspension of the
    inventory: pcdd, 1 - (2/3) phi_2D (lambda is calibrated so that the
    particles' mean is the slab's solid volume fraction); cell, the PAF
    mapping's eps_3D of phi_2D (physics.md 3.1)."""
    if choice.porosity == "pcdd":
        return max(1.0 - 2.0 / 3.0 * solid_fraction_2d, eps_min)
    return float(max(1.0 - kernels.EPS_2D_TO_3D * solid_fraction_2d ** 1.5, eps_min))


def law_drag(choice: drag.DragChoice, slip, eps, d_p, rho_g, mu_g):
    """The uncorrected law's drag magnitude |F| at speed |slip| and porosity eps."""
    speed = np.abs(np.asarray(slip, float))
    return drag.LAWS[choice.law].per_slip(speed, np.asarray(eps, float), d_p, rho_g, mu_g) * speed


def momentum_balance(case, eps_gas: float, dpdy: float, wall_particles: float, wall_gas: float,
                     solids_acceleration: float = 0.0) -> dict:
    """Per slab volume D L d_p [N/m3]: the driving pressure gradient's force
    on the gas and the particles, the weight of each phase, the walls' force
    on each (negative: holding back), the rate of change of the solids'
    momentum (their mean acceleration [m/s2] times their mass), and the
    ratio of the drive to what it carries: to the weights and the walls (1
    when stationary) and to those and the solids' acceleration (1 at any
    time: the period's momentum balance)."""
    volume = case.width * case.height * case.diameter
    solids_volume = case.n_particles * math.pi * case.diameter ** 3 / 6
    drive = -dpdy * (eps_gas + solids_volume / volume)
    weight_solids = case.slab_solids_density() * case.gravity
    weight_gas = case.rho_gas * eps_gas * case.gravity
    hold = -(wall_particles + wall_gas) / volume
    carried = weight_solids + weight_gas + hold
    accelerating = case.slab_solids_density() * solids_acceleration
    return {"drive_N_m3": drive, "weight_solids_N_m3": weight_solids, "weight_gas_N_m3": weight_gas,
            "wall_hold_particles_N_m3": -wall_particles / volume, "wall_hold_gas_N_m3": -wall_gas / volume,
            "solids_momentum_rate_N_m3": accelerating,
            "drive_over_weight_and_walls": drive / carried if carried else math.nan,
            "drive_over_weight_walls_and_acceleration": (drive / (carried + accelerating)
                                                         if carried + accelerating else math.nan),
            "pressure_gradient_over_mixture_weight": -dpdy / (weight_solids + weight_gas)}


def _window_mean(times, values, t_from, t_to=math.inf):
    times, values = np.asarray(times, float), np.asarray(values, float)
    pick = (times >= t_from - 1e-12) & (times <= t_to + 1e-12)
    return float(values[pick].mean()) if pick.any() else math.nan, pick


def developed_flow(case, run_dir: Path, snapshots, fields, t_from: float,
                   t_to: float = math.inf) -> tuple[dict, dict]:
    """The developed flow of a periodic run over t_from <= t <= t_to: (summary, tables)."""
    def inside(t):
        return t_from - 1e-12 <= t <= t_to + 1e-12

    run_dir = Path(run_dir)
    drive = drive_series(run_dir / "cfd")
    dem_log = run_dir / "dem" / "log.liggghts"
    thermo = run_outputs.thermo_table(dem_log.read_text(errors="replace")) if dem_log.is_file() else {}
    choice = case.drag_choice
    solids = _solids_motion(case, thermo, t_from, t_to)
    gas = _gas_state(case, fields, drive, inside, t_from, t_to)
    samples = _particle_samples(case, snapshots, gas["cells"], inside)

    v_mean, eps_gas = solids["mean_vy"], gas["eps"]
    phi_2d = case.n_particles * math.pi * case.diameter ** 2 / 4 / (case.width * case.height)
    eps_law = homogeneous_porosity(choice, phi_2d, case.eps_min)
    slip_mean = case.inlet_velocity / eps_gas - v_mean if eps_gas > 0 else math.nan
    # the law at each snapshot's mean state (its solids' mean velocity: the
    # same instant as its drag), over the snapshots
    snapshot_slip = case.inlet_velocity / eps_gas - np.array(samples["mean_vy"]) if eps_gas > 0 else np.array([])
    homogeneous = (float(np.mean(law_drag(choice, snapshot_slip, eps_law, case.diameter, case.rho_gas,
                                          case.mu_gas))) if snapshot_slip.size else math.nan)
    measured = _mean_or_nan(samples["drag"])
    own_law = _mean_or_nan(samples["own_law"])
    g_star = float(kernels.saturated_flux(case.inlet_velocity, case.diameter, case.density, case.rho_gas,
                                          case.mu_gas, case.gravity))
    g_slab = case.slab_solids_density() * v_mean
    g_3d = _mean_or_nan(samples["g3d"])
    wall_particles = solids["wall_force"]

    def ratio(a, b):
        return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan

    summary = {
        "solids_mean_vy_m_s": v_mean,
        "G_s_slab": g_slab, "G_s_3d": g_3d, "correlation_G_s_star": g_star,
        "ratio_slab_to_correlation": ratio(g_slab, g_star), "ratio_3d_to_correlation": ratio(g_3d, g_star),
        "G_s_slab_halves": solids["flux_halves"],
        "stationarity": "the slab flux over the first and second halves of the averaging window",
        "gas_mean_porosity": eps_gas,
        "gas_interstitial_m_s": case.inlet_velocity / eps_gas if eps_gas > 0 else math.nan,
        "mean_slip_m_s": slip_mean,
        # the slip the particles feel: the gas in each one's cell less its velocity
        "particle_mean_slip_m_s": _mean_or_nan(samples["own_slip"]),
        "superficial_mean_m_s": gas["superficial"], "superficial_worst_relative_error": gas["worst"],
        "controller_settling_steps": settling_steps(drive["superficial"], drive["target"]),
        "driving_pressure_gradient_Pa_m": -gas["dpdy"],
        "momentum_balance": momentum_balance(case, eps_gas, gas["dpdy"], 0.0 if math.isnan(wall_particles)
                                             else wall_particles, gas["wall_force"], solids["acceleration"]),
        "wall_forces_recorded": not math.isnan(wall_particles),
        "heterogeneity": {
            "mean_drag_N": measured, "law_at_mean_state_N": homogeneous, "law_porosity": eps_law,
            "index_mean_state": ratio(measured, homogeneous),
            "law_at_own_state_N": own_law,
            "index_own_state": ratio(measured, own_law) if samples["own_law"] else math.nan,
        },
        "share_moving_down": _mean_or_nan(samples["down"]),
        "downward_flux_kg_m2s": _mean_or_nan(samples["down_flux"]),
        "snapshots": len(samples["drag"]), "gas_fields": gas["fields"],
    }
    x = (np.arange(case.nx) + 0.5) * case.width / case.nx
    vy_sum, m_sum = samples["column_vy"], samples["column_count"]
    with np.errstate(invalid="ignore"):
        profile = {"x_m": x, "r_over_R": (x - case.width / 2) / (case.width / 2),
                   "eps": np.mean(gas["columns"], axis=0) if gas["columns"] else np.full(case.nx, np.nan),
                   "solids_vy_m_s": np.where(m_sum > 0, vy_sum / np.where(m_sum > 0, m_sum, 1), np.nan)}
    series = {"time_s": drive["time"], "superficial_m_s": drive["superficial"], "target_m_s": drive["target"],
              "dpdy_Pa_m": drive["dpdy"], "wall_force_gas_N": drive["wall_force_gas"]}
    mean_vy = thermo.get("mean_vy", np.zeros(0))
    solids_table = {"time_s": thermo.get("time", np.zeros(0)), "mean_vy_m_s": mean_vy,
                    "G_s_slab_kg_m2s": case.slab_solids_density() * mean_vy}
    return summary, {"profile": profile, "drive": series, "solids": solids_table}


def _mean_or_nan(values) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def _solids_motion(case, thermo: dict, t_from: float, t_to: float) -> dict:
    """From the progress rows (each the mean at its step): the solids' mean
    velocity over the window, the slab flux over its two halves, their mean
    acceleration (the change of <v_y> between its ends) and the walls'
    vertical force on them (NaN when the run kept none)."""
    t_thermo = thermo.get("time", np.zeros(0))
    v_mean, late = _window_mean(t_thermo, thermo.get("mean_vy", np.zeros(0)), t_from, t_to)
    halves = np.array_split(thermo["mean_vy"][late], 2) if late.sum() >= 2 else []
    rows = np.nonzero(late)[0]
    acceleration = ((thermo["mean_vy"][rows[-1]] - thermo["mean_vy"][rows[0]])
                    / (t_thermo[rows[-1]] - t_thermo[rows[0]]) if rows.size >= 2 else 0.0)
    wall_force = math.nan
    if "wall_fy_left" in thermo:
        wall_force, _ = _window_mean(t_thermo, thermo["wall_fy_left"] + thermo["wall_fy_right"], t_from, t_to)
    return {"mean_vy": v_mean, "flux_halves": [case.slab_solids_density() * float(h.mean()) for h in halves],
            "acceleration": acceleration, "wall_force": wall_force}


def _gas_state(case, fields, drive: dict, inside, t_from: float, t_to: float) -> dict:
    """The gas over the window: its porosity over the riser and per cell
    column, its cells at each write (by CFD step), the drive's pressure
    gradient, the walls' force on it, its superficial velocity and that
    velocity's worst relative error against the target."""
    eps_means, columns, cells_at = [], [], {}
    for time, folder in fields:
        if inside(time):
            cells = run_outputs.read_cells(folder, case.nx, case.ny)
            eps_means.append(float(cells.eps.mean()))
            columns.append(cells.eps.mean(axis=0))
            cells_at[round(time / case.cfd_dt)] = cells
    dpdy, late_drive = _window_mean(drive["time"], drive["dpdy"], t_from, t_to)
    wall_force, _ = _window_mean(drive["time"], drive["wall_force_gas"], t_from, t_to)
    superficial, _ = _window_mean(drive["time"], drive["superficial"], t_from, t_to)
    worst = (float(np.max(np.abs(drive["superficial"][late_drive] / drive["target"][late_drive] - 1.0)))
             if late_drive.any() else math.nan)
    return {"eps": _mean_or_nan(eps_means), "columns": columns, "cells": cells_at, "fields": len(eps_means),
            "dpdy": dpdy, "wall_force": wall_force, "superficial": superficial, "worst": worst}


def _particle_samples(case, snapshots, gas_cells: dict, inside) -> dict:
    """Per snapshot in the window: the 3D-equivalent flux, the share moving
    down and their flux, the mean drag and velocity, and where the gas was
    written at the same step the mean slip each particle feels and the
    law's drag at each one's own state; per cell column the sum of v_y and
    the particle count."""
    volume = case.width * case.height * case.diameter
    choice, mass, dx = case.drag_choice, case.material.mass, case.width / case.nx
    out = {k: [] for k in ("g3d", "drag", "own_law", "own_slip", "down", "down_flux", "mean_vy")}
    out["column_vy"], out["column_count"] = np.zeros(case.nx), np.zeros(case.nx)
    for step, path in snapshots:
        if not inside(step * case.dem_dt):
            continue
        parts = run_outputs.read_particles(path, case.dem_dt)
        vy = parts["vy"]
        if "cell_eps" in parts.columns:
            out["g3d"].append(float(np.sum(mass * kernels.pseudo_2d_weight(parts["cell_eps"]) * vy) / volume))
        out["down"].append(float(np.mean(vy < 0)))
        out["down_flux"].append(float(np.sum(mass * -vy[vy < 0]) / volume))
        column = np.clip((parts["x"] / dx).astype(int), 0, case.nx - 1)
        np.add.at(out["column_vy"], column, vy)
        np.add.at(out["column_count"], column, 1.0)
        out["drag"].append(float(parts["drag_y"].mean()))
        out["mean_vy"].append(float(vy.mean()))
        cells = gas_cells.get(round(step / case.interval))
        if cells is not None:
            j, i = run_outputs.particle_cells(parts, case.nx, case.ny, case.width, case.height)
            slip = cells.u[j, i, 1] - vy
            out["own_slip"].append(float(slip.mean()))
            eps = parts["eps"] if choice.porosity == "pcdd" else parts["cell_eps"]
            own = law_drag(choice, slip, np.maximum(eps, case.eps_min), case.diameter, case.rho_gas,
                           case.mu_gas) * np.sign(slip)
            out["own_law"].append(float(own.mean()))
    return out
