"""liggfoam verify: the verification ladder's numbers from a run of one of
``cases/verification/`` and the independent values they are checked
against.

- settling: one particle released at rest in still gas (one-way momentum
  coupling): its velocity against time (the LIGGGHTS log's centre-of-mass
  velocity) against the chosen drag law integrated with an ODE solver at
  the porosity a lone particle sees, and the Stokes and Schiller-Naumann
  terminal velocities;
- packed-bed: a settled bed with gas blown through it below minimum
  fluidization: the pressure gradient inside the bed (between cell rows
  below its surface, as a pair of pressure probes measures it) against the
  Ergun equation with the porosity of those rows; and the pressure drop
  over the whole bed (the gas's own pressure at the inlet and outlet
  faces, less the gas column's weight) against Ergun cell by cell and with
  one bulk porosity (the bed's surface, where the porosity jumps within a
  cell, makes those two differ);
- fluidization: the same bed with the inlet velocity ramped through
  minimum fluidization: the pressure drop against the velocity, its
  plateau against the bed's buoyant weight per area, u_mf read from the
  curve against the drag law's own u_mf at the bed's porosities, the
  Wen & Yu estimate and Ergun at the bed's porosity;
- riser-momentum: a short riser in developed flow: the pressure drop
  against the sum of what it carries (weights, wall friction on the solids
  and the gas, the momentum taken out at the top, the change of the
  riser's momentum, the pseudo-2D pressure-force mismatch).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..base import foam_io
from ..base.atomic_files import write_text
from ..models import kernels
from ..runs import run_outputs
from ..inputs.case import RunCase

KINDS = ("settling", "packed-bed", "fluidization", "riser-momentum", "plug")


# --- independent values -------------------------------------------------------

def particle_volume(d_p: float) -> float:
    return math.pi * d_p**3 / 6.0


def stokes_terminal_velocity(case: RunCase) -> float:
    """(rho_p - rho_g) g d_p^2 / (18 mu): the creeping-flow limit."""
    return (case.density - case.rho_gas) * case.gravity * case.diameter**2 / (18.0 * case.mu_gas)


def schiller_naumann_terminal_velocity(case: RunCase) -> float:
    """The speed at which the Schiller-Naumann drag of a lone sphere carries
    its buoyant weight."""
    volume, d = particle_volume(case.diameter), case.diameter
    weight = (case.density - case.rho_gas) * volume * case.gravity

    def excess(speed):
        re = case.rho_gas * speed * d / case.mu_gas
        drag = 3.0 * math.pi * case.mu_gas * d * speed * (1.0 + 0.15 * re**0.687)
        return drag - weight
    return brentq(excess, 1e-9, 10.0 * stokes_terminal_velocity(case), xtol=1e-14, rtol=1e-13)


def lone_particle_porosity(case: RunCase) -> float:
    """eps_i of a lone particle with lambda calibrated on it: its own kernel
    term equals the riser's solid fraction, 1 - (pi d^2 / 6) / (D L)."""
    if case.pcdd_lambda > 0:
        return 1.0 - case.pcdd_lambda * kernels.morris_quintic_2d(
            0.0, case.smoothing_factor * case.diameter) * math.pi * case.diameter**2 / 6.0
    return 1.0 - math.pi * case.diameter**2 / 6.0 / (case.width * case.height)


def settling_law(case: RunCase, times: np.ndarray, eps: float) -> np.ndarray:
    """Vertical velocity at ``times`` of a particle released at rest in gas at
    rest: m dv/dt = -(m - rho_g V) g + F_d(0 - v) (the buoyancy is the gas's
    hydrostatic pressure gradient on the particle's volume)."""
    volume = particle_volume(case.diameter)
    mass = case.density * volume
    gas, at_rest = np.zeros((1, 2)), np.array([eps])

    def rhs(_, v):
        drag = case.drag_choice.force(gas, np.array([[0.0, v[0]]]), at_rest, case.diameter, case.rho_gas,
                                      case.mu_gas)[0, 1]
        return [(-(mass - case.rho_gas * volume) * case.gravity + drag) / mass]
    solution = solve_ivp(rhs, (0.0, float(times[-1])), [0.0], t_eval=times, method="DOP853",
                         rtol=1e-11, atol=1e-14)
    return solution.y[0]


def buoyant_weight_per_area(case: RunCase, n_particles: int | None = None) -> float:
    """The bed's weight less the gas it displaces, per area of the slab's
    cross-section D d_p [Pa]: the pressure drop that carries a fluidized bed."""
    n = case.n_particles if n_particles is None else n_particles
    return (n * (case.density - case.rho_gas) * particle_volume(case.diameter) * case.gravity
            / (case.width * case.diameter))


def ergun_gradient(u: float, eps: float, case: RunCase) -> float:
    """Ergun's pressure gradient [Pa/m] at superficial velocity u and porosity eps."""
    d = case.diameter
    return (150.0 * case.mu_gas * u * (1 - eps)**2 / (eps**3 * d**2)
            + 1.75 * case.rho_gas * u**2 * (1 - eps) / (eps**3 * d))


def ergun_minimum_fluidization(eps: float, case: RunCase) -> float:
    """The superficial velocity at which Ergun's pressure gradient carries the
    bed's buoyant weight per volume, (1 - eps) (rho_p - rho_g) g."""
    weight = (1 - eps) * (case.density - case.rho_gas) * case.gravity
    return brentq(lambda u: ergun_gradient(u, eps, case) - weight, 0.0, 10.0, xtol=1e-14)


def law_minimum_fluidization(case: RunCase, particle_eps: float, cell_eps: float) -> float:
    """u_mf of the run's own drag law in a bed whose particles see
    ``particle_eps`` (their eps_i; the cell porosity for a cell law) and
    whose cells have ``cell_eps``: the superficial velocity at which the drag
    on a resting particle, at the interstitial slip u / cell_eps, carries its
    buoyant weight less what the bed's pressure gradient already does, the
    solid share 1 - cell_eps of it (the particle's -V_p grad p)."""
    volume = particle_volume(case.diameter)
    needed = (case.density - case.rho_gas) * volume * case.gravity * cell_eps
    seen = np.array([cell_eps if case.drag_porosity == "cell" else particle_eps])

    def excess(u):
        drag = case.drag_choice.force(np.array([[0.0, u / cell_eps]]), np.zeros((1, 2)), seen, case.diameter,
                                      case.rho_gas, case.mu_gas)[0, 1]
        return drag - needed
    return brentq(excess, 1e-9, 10.0, xtol=1e-14)


def wen_yu_minimum_fluidization(case: RunCase) -> float:
    """Wen & Yu's correlation: Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7."""
    d = case.diameter
    archimedes = case.rho_gas * (case.density - case.rho_gas) * case.gravity * d**3 / case.mu_gas**2
    reynolds = math.sqrt(33.7**2 + 0.0408 * archimedes) - 33.7
    return reynolds * case.mu_gas / (case.rho_gas * d)


# --- what the run measured ----------------------------------------------------

def inlet_velocity_at(case: RunCase, t: np.ndarray) -> np.ndarray:
    """The superficial inlet velocity of the run's ramp at times t."""
    t = np.asarray(t, float)
    if case.inlet_ramp_time > 0:
        share = np.clip((t - case.inlet_ramp_start) / case.inlet_ramp_time, 0.0, 1.0)
    else:
        share = (t >= case.inlet_ramp_start).astype(float)
    return case.inlet_velocity * share


def bed_pressure_drops(run_dir: Path) -> dict[str, np.ndarray]:
    """From each written gas time folder (t > 0): the time, the superficial
    inlet velocity, the pressure drop over the riser [Pa] less the gas
    column's weight rho_g g L (so the part the particles make), the bed's
    porosity (the median of the cells that hold particles, eps < 0.95) and
    the bed's height at that porosity holding the solid the gas sees
    (sum over cells of (1 - eps) dx dy, over D (1 - eps_bed))."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    out = {key: [] for key in ("time", "pressure_drop", "bed_porosity", "bed_height", "porosity_field",
                               "interior_gradient", "interior_porosity", "interior_rows")}
    cell_area = case.width * case.height / (case.nx * case.ny)
    for t, folder in foam_io.time_folders(run_dir / "cfd"):
        if t <= 0 or not (folder / "p").is_file() or not (folder / "eps").is_file():
            continue
        p = folder / "p"
        drop = (foam_io.read_patch_field(p, "inlet").mean() - foam_io.read_patch_field(p, "outlet").mean())
        eps = foam_io.read_internal_field(folder / "eps")
        held = eps[eps < 0.95]
        bed_eps = float(np.median(held)) if held.size else 1.0
        solid = float(np.sum(1.0 - eps)) * cell_area / case.width
        out["time"].append(t)
        out["pressure_drop"].append(drop * case.rho_gas - case.rho_gas * case.gravity * case.height)
        out["bed_porosity"].append(bed_eps)
        out["bed_height"].append(solid / (1.0 - bed_eps) if bed_eps < 1 else 0.0)
        out["porosity_field"].append(eps)
        rows = (eps.reshape(case.ny, case.nx).mean(axis=1),
                foam_io.read_internal_field(p).reshape(case.ny, case.nx).mean(axis=1) * case.rho_gas)
        gradient, porosity, top = interior_gradient(*rows, case)
        out["interior_gradient"].append(gradient)
        out["interior_porosity"].append(porosity)
        out["interior_rows"].append(top)
    table = {key: np.array(values) for key, values in out.items()}
    table["velocity"] = inlet_velocity_at(case, table["time"])
    # Ergun cell by cell: each cell's porosity over its height, summed up the
    # riser and averaged across it (a cell without particles adds nothing)
    dy = case.height / case.ny
    table["ergun_cells"] = np.array([np.sum(ergun_gradient(u, field, case)) * dy / case.nx
                                     for u, field in zip(table["velocity"], table.pop("porosity_field"))])
    return table


def interior_gradient(row_porosity: np.ndarray, row_pressure: np.ndarray, case: RunCase,
                      tolerance: float = 0.01) -> tuple[float, float, int]:
    """The pressure gradient [Pa/m] inside a bed resting on the bottom, less
    the gas's weight, as a pressure probe pair would measure it: between the
    centres of the bottom row and of the highest row r such that rows 0 to
    r + 1 all have the bottom row's porosity within ``tolerance`` (the bed's
    surface and its porosity jump left out). Returns it, the rows' mean
    porosity and r (0 and nan where the bed is not two rows deep)."""
    uniform = np.abs(row_porosity - row_porosity[0]) < tolerance
    depth = int(np.argmin(uniform)) if not uniform.all() else uniform.size
    top = depth - 2
    if top < 1:
        return float("nan"), float("nan"), 0
    dy = case.height / case.ny
    gradient = (row_pressure[0] - row_pressure[top]) / (top * dy) - case.rho_gas * case.gravity
    return float(gradient), float(row_porosity[:top + 1].mean()), top


def law_gradient_cells(case: RunCase, eps: np.ndarray, seen: np.ndarray) -> np.ndarray:
    """-dp/dy [Pa/m] the run's drag law gives a fixed 3D bed, cell by cell:
    the gas at the inlet's superficial velocity (interstitial u0 / eps)
    through particles at rest, (1 - eps) / V_p of them per volume, each
    taking F_d at the porosity its law sees (``seen``: the cell's for a
    cell law, its particles' mean eps_i for PCDD), the gas's share eps of
    the pressure gradient carrying them: eps dp/dy = -(1 - eps) F_d / V_p.
    With Gidaspow's law below eps = 0.8 it is Ergun's. A cell without
    particles (seen = nan) carries nothing."""
    eps, seen = np.asarray(eps, float), np.asarray(seen, float)
    held = np.isfinite(seen) & (eps < 1.0)
    out = np.zeros(eps.shape)
    if held.any():
        gas = np.zeros((int(held.sum()), 2))
        gas[:, 1] = case.inlet_velocity / eps[held]
        drag = case.drag_choice.force(gas, np.zeros_like(gas), seen[held], case.diameter, case.rho_gas,
                                      case.mu_gas)[:, 1]
        out[held] = (1.0 - eps[held]) * drag / (eps[held] * particle_volume(case.diameter))
    return out


def face_flux_consistency(run_dir: Path, case: RunCase, folders: list[Path], dense_below: float = 0.8) -> dict:
    """How far the gas's cell-centred velocity, which the particles see, is
    from the face fluxes, which the pressure equation keeps conservative:
    on every internal face normal to y, the cells' eps U_y interpolated to
    the face times its area, less epsPhi, over u0 times the area. Mean and
    rms over the written times in ``folders``, for the faces between dense
    cells (face porosity below ``dense_below``) and for all. A gas solution
    whose cell velocity has decoupled from its fluxes (a CFD time step
    short against the bed's drag relaxation) shows tens of per cent."""
    mesh = Path(run_dir) / "cfd" / "constant" / "polyMesh"
    neighbour = foam_io.read_label_list(mesh / "neighbour")
    owner = foam_io.read_label_list(mesh / "owner")[:neighbour.size]
    # blockMesh numbers the cells i + nx j: a face whose neighbour is nx on is normal to y
    vertical = (neighbour - owner) == case.nx
    a, b = owner[vertical], neighbour[vertical]
    area = case.width / case.nx * case.diameter
    found = {"dense": [], "all": []}
    for folder in folders:
        eps = foam_io.read_internal_field(folder / "eps")
        uy = foam_io.read_internal_field(folder / "U")[:, 1]
        flux = foam_io.read_internal_field(folder / "epsPhi")[:neighbour.size]
        mismatch = ((0.5 * (eps[a] * uy[a] + eps[b] * uy[b]) * area - flux[vertical])
                    / (case.inlet_velocity * area))
        dense = 0.5 * (eps[a] + eps[b]) < dense_below
        found["all"].append(mismatch)
        found["dense"].append(mismatch[dense])
    out = {}
    for name, parts in found.items():
        values = np.concatenate(parts) if parts else np.zeros(0)
        out[f"{name}_mean"] = float(values.mean()) if values.size else float("nan")
        out[f"{name}_rms"] = float(np.sqrt(np.mean(values**2))) if values.size else float("nan")
        out[f"{name}_faces"] = int(values.size)
    return out


def bed_structure(run_dir: Path, case: RunCase, folders: dict[float, Path]) -> dict:
    """Where a fixed bed's pressure drop departs from its drag law's, from
    each gas time folder in ``folders`` (by time) at which a particle
    snapshot was written too:

    - the law cell by cell (``law_gradient_cells``), summed up the column
      (its whole-bed drop) and over the bed's interior rows (those of
      ``interior_gradient``);
    - the drag the particles feel (the dump's), each over its cell's eps,
      per slab area: the pressure drop that carries it if the gas's
      momentum balance holds cell by cell;
    - the pseudo-2D mapping inside the bed: the drag the gas takes there
      over the 3D bed's, (2/3)(1 - eps_2D) / (1 - eps_3D) (1 with
      pseudo_2d consistent), the share of cells at the eps_min bound, the
      particles' own eps_i against their cells';
    - channelling: the gas's superficial flux eps U_y in the two wall
      columns over the core's, in the interior rows, and the 2D porosity
      there (the 3D porosity at its bound hides it);
    - rows: each row's porosity, pressure and law gradient (a figure's
      profile)."""
    snapshots = {round(step * case.dem_dt, 9): path for step, path in run_outputs.complete_snapshots(run_dir)}
    dx, dy = case.width / case.nx, case.height / case.ny
    third = 2.0 / 3.0
    keys = ("law_gradient", "law_cells_pressure_drop", "particle_drag_pressure_drop", "count_factor",
            "cells_at_eps_min", "particle_porosity", "wall_flux_over_core", "wall_eps2d", "core_eps2d")
    found = {key: [] for key in keys}
    rows = {}
    for t, folder in folders.items():
        if t not in snapshots:
            continue
        cells = run_outputs.read_cells(folder, case.nx, case.ny)
        particles = run_outputs.read_particles(snapshots[round(t, 9)], case.dem_dt)
        iy, ix = run_outputs.particle_cells(particles, case.nx, case.ny, case.width, case.height)
        count = np.zeros((case.ny, case.nx))
        summed = np.zeros((case.ny, case.nx))
        np.add.at(count, (iy, ix), 1.0)
        np.add.at(summed, (iy, ix), particles["eps"])
        with np.errstate(invalid="ignore", divide="ignore"):
            mean_eps_i = np.where(count > 0, summed / count, np.nan)
        eps = cells.eps
        seen = np.where(count > 0, eps if case.drag_porosity == "cell" else mean_eps_i, np.nan)
        law = law_gradient_cells(case, eps, seen)
        p = cells.p * case.rho_gas
        _, _, top = interior_gradient(eps.mean(axis=1), p.mean(axis=1), case)
        if top < 1:
            continue
        inside = slice(0, top + 1)
        eps2d = cells.eps2d if cells.eps2d is not None else 1.0 - count * math.pi * case.diameter**2 / 4 / (dx * dy)
        flux = eps * cells.u[:, :, 1]
        found["law_gradient"].append(float(law[inside].mean()))
        found["law_cells_pressure_drop"].append(float(law.sum()) * dy / case.nx)
        # the drag the particles feel, as the pressure drop that would carry
        # it: each one's over its cell's gas share eps, per slab area
        found["particle_drag_pressure_drop"].append(
            float(np.sum(particles["drag_y"] / eps[iy, ix])) / (case.width * case.diameter))
        factor = (np.ones(top + 1) if case.pseudo_2d == "consistent"
                  else third * (1.0 - eps2d[inside]) / (1.0 - eps[inside]))
        found["count_factor"].append(float(factor.mean()))
        found["cells_at_eps_min"].append(float(np.mean(eps[inside] <= case.eps_min + 1e-9)))
        found["particle_porosity"].append(float(np.nanmean(mean_eps_i[inside])))
        found["wall_flux_over_core"].append(float(flux[inside][:, [0, -1]].mean() / flux[inside][:, 1:-1].mean()))
        found["wall_eps2d"].append(float(eps2d[inside][:, [0, -1]].mean()))
        found["core_eps2d"].append(float(eps2d[inside][:, 1:-1].mean()))
        rows = {"row_height": ((np.arange(case.ny) + 0.5) * dy).tolist(), "row_porosity": eps.mean(axis=1).tolist(),
                "row_pressure": p.mean(axis=1).tolist(), "row_law_gradient": law.mean(axis=1).tolist()}
    if not found["law_gradient"]:
        raise ValueError(f"{run_dir}: no time with both the gas fields and a particle snapshot in the bed's "
                         f"steady window (dump_every DEM steps must be a multiple of cfd_write_every CFD steps)")
    return {**{key: float(np.mean(values)) for key, values in found.items()}, "samples": len(found["law_gradient"]),
            "rows": rows}


# --- the checks ---------------------------------------------------------------

def check_settling(run_dir: Path) -> dict:
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    thermo = run_outputs.thermo_table((run_dir / "dem" / "log.liggghts").read_text())
    times, velocity = thermo["time"], thermo["mean_vy"]
    eps = lone_particle_porosity(case)
    law = settling_law(case, times, eps)
    terminal = law[-1]
    deviation = np.abs(velocity - law) / abs(terminal)
    return {
        "kind": "settling", "drag": case.drag_choice.liggghts_words(), "momentum_coupling": case.momentum_coupling,
        "porosity_seen": eps,
        "final_velocity": float(velocity[-1]), "law_final_velocity": float(terminal),
        "max_deviation_over_terminal": float(deviation.max()),
        "at_time": float(times[int(deviation.argmax())]),
        "stokes_terminal": -stokes_terminal_velocity(case),
        "schiller_naumann_terminal": -schiller_naumann_terminal_velocity(case),
        "relaxation_time": case.density * case.diameter**2 / (18 * case.mu_gas),
        "series": {"time": times.tolist(), "velocity": velocity.tolist(), "law": law.tolist()},
    }


def check_packed_bed(run_dir: Path, settle_after: float = 0.01) -> dict:
    """Means over the written times from ``settle_after`` s after the inlet
    velocity reached its value to the end."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    table = bed_pressure_drops(run_dir)
    steady = table["time"] >= case.inlet_ramp_start + case.inlet_ramp_time + settle_after
    if not steady.any():
        raise ValueError(f"{run_dir}: no gas output {settle_after} s after the inlet reached its velocity")
    drop = float(table["pressure_drop"][steady].mean())
    eps = float(table["bed_porosity"][steady].mean())
    height = float(table["bed_height"][steady].mean())
    bulk = ergun_gradient(case.inlet_velocity, eps, case) * height
    cells = float(table["ergun_cells"][steady].mean())
    gradient = float(table["interior_gradient"][steady].mean())
    interior_eps = float(table["interior_porosity"][steady].mean())
    ergun = ergun_gradient(case.inlet_velocity, interior_eps, case)
    written = {round(t, 9): f for t, f in foam_io.time_folders(run_dir / "cfd")}
    folders = {round(t, 9): written[round(t, 9)] for t in table["time"][steady]}
    structure = bed_structure(run_dir, case, folders)
    consistency = face_flux_consistency(run_dir, case, list(folders.values()))
    law, law_cells = structure["law_gradient"], structure["law_cells_pressure_drop"]
    dy = case.height / case.ny
    structure_numbers = {
        "law_gradient": law, "ratio_to_law": gradient / law,
        "gas_weight_gradient": case.rho_gas * case.gravity,
        "law_cells_pressure_drop": law_cells, "ratio_to_law_cells": drop / law_cells,
        "particle_drag_pressure_drop": structure["particle_drag_pressure_drop"],
        "ratio_to_particle_drag": drop / structure["particle_drag_pressure_drop"],
        # what the whole bed misses beyond the interior's own ratio to its
        # law, in rows of the interior's measured gradient: a loss at the
        # bed's surface is a fixed part of a row whatever the bed's depth
        "surface_loss_rows": (gradient / law * law_cells - drop) / (gradient * dy),
        "interior_count_factor": structure["count_factor"],
        "interior_cells_at_eps_min": structure["cells_at_eps_min"],
        "interior_particle_porosity": structure["particle_porosity"],
        "wall_flux_over_core": structure["wall_flux_over_core"],
        "wall_eps2d": structure["wall_eps2d"], "core_eps2d": structure["core_eps2d"],
        "structure_samples": structure["samples"],
        # the cells' eps U_y at the y-faces less the face flux, over u0
        "face_flux_mismatch": consistency,
    }
    return {
        "kind": "packed-bed", "drag": case.drag_choice.liggghts_words(), "velocity": case.inlet_velocity,
        "interior_gradient": gradient, "interior_porosity": interior_eps,
        "interior_rows": int(table["interior_rows"][steady].min()),
        "ergun_gradient": ergun, "ratio_to_ergun": gradient / ergun,
        "pressure_drop": drop, "pressure_drop_std": float(table["pressure_drop"][steady].std()),
        "ergun_cells_pressure_drop": cells, "ratio_to_ergun_cells": drop / cells,
        "bed_porosity": eps, "bed_height": height, "ergun_bulk_pressure_drop": bulk,
        "ratio_to_ergun_bulk": drop / bulk,
        "buoyant_weight_per_area": buoyant_weight_per_area(case),
        "ergun_minimum_fluidization": ergun_minimum_fluidization(eps, case),
        "averaged_from": float(table["time"][steady][0]),
        **structure_numbers,
        "series": {**{key: values.tolist() for key, values in table.items()}, **structure["rows"]},
    }


def check_fluidization(run_dir: Path, fixed_share: float = 0.5, plateau_from: float = 1.5) -> dict:
    """u_mf where the fixed-bed line (a fit through the origin of the points
    below ``fixed_share`` of the plateau, the bed settled) meets the plateau
    (the mean pressure drop above ``plateau_from`` times a first u_mf
    estimate, the velocity where the drop first reaches 95 % of the buoyant
    weight)."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    table = bed_pressure_drops(run_dir)
    weight = buoyant_weight_per_area(case)
    ramping = (table["time"] > case.inlet_ramp_start) & (table["velocity"] > 0)
    u, drop = table["velocity"][ramping], table["pressure_drop"][ramping]
    reached = np.nonzero(drop >= 0.95 * weight)[0]
    if not reached.size:
        raise ValueError(f"{run_dir}: the pressure drop never reaches 95 % of the bed's buoyant weight "
                         f"({drop.max():.3g} of {weight:.3g} Pa): the ramp ends below minimum fluidization")
    first = u[reached[0]]
    on_plateau = u >= plateau_from * first
    if not on_plateau.any():
        raise ValueError(f"{run_dir}: the ramp ends below {plateau_from} u_mf: no plateau to average")
    plateau = float(drop[on_plateau].mean())
    fixed = (drop <= fixed_share * plateau) & (np.arange(u.size) < reached[0])
    slope = float(np.sum(u[fixed] * drop[fixed]) / np.sum(u[fixed] ** 2)) if fixed.sum() >= 2 else float("nan")
    eps = float(table["bed_porosity"][ramping][fixed].mean()) if fixed.any() else float("nan")
    # the particles' own porosity eps_i in the settled bed: the snapshot
    # nearest the ramp's start
    snapshots = run_outputs.complete_snapshots(run_dir)
    particle_eps = float("nan")
    if snapshots:
        step, path = min(snapshots, key=lambda item: abs(item[0] * case.dem_dt - case.inlet_ramp_start))
        particle_eps = float(run_outputs.read_particles(path, case.dem_dt)["eps"].mean())
    law = (law_minimum_fluidization(case, particle_eps, eps)
           if math.isfinite(eps) and math.isfinite(particle_eps) else float("nan"))
    return {
        "kind": "fluidization", "drag": case.drag_choice.liggghts_words(), "hamaker": case.hamaker,
        "plateau_pressure_drop": plateau, "plateau_std": float(drop[on_plateau].std()),
        "buoyant_weight_per_area": weight, "plateau_over_weight": plateau / weight,
        "fixed_bed_slope": slope, "fixed_bed_points": int(fixed.sum()), "bed_porosity": eps,
        "minimum_fluidization": plateau / slope if slope > 0 else float("nan"),
        "first_at_95_percent": float(first),
        "particle_porosity": particle_eps, "law_minimum_fluidization": law,
        "wen_yu_minimum_fluidization": wen_yu_minimum_fluidization(case),
        "ergun_minimum_fluidization": ergun_minimum_fluidization(eps, case) if math.isfinite(eps) else None,
        "series": {key: values.tolist() for key, values in table.items()},
    }


def _vertical_gradient(p: np.ndarray, p_inlet: np.ndarray, p_outlet: np.ndarray, dy: float) -> np.ndarray:
    """d p / dy per cell, Gauss linear as pcddFoam's fvc::grad: the face values
    interpolated between cell centres, the boundary faces' own."""
    faces = np.vstack([p_inlet[None, :], 0.5 * (p[1:] + p[:-1]), p_outlet[None, :]])
    return (faces[1:] - faces[:-1]) / dy


def _riser_momentum_terms(case, samples, area: float) -> tuple[dict, list, list]:
    """Per sampled time (gas fields and the snapshot of the same time): the
    balance's terms per area [Pa], the riser's momentum (solids, gas) per
    area and the particle count."""
    dx, dy = case.width / case.nx, case.height / case.ny
    cell_volume = dx * dy * case.diameter
    volume = particle_volume(case.diameter)
    mass, rho, g = case.density * volume, case.rho_gas, case.gravity
    terms = {k: [] for k in ("pressure_drop", "gas_weight", "gas_wall_force", "gas_outflux", "pseudo_2d",
                             "drag_on_gas", "gas_pressure_on_solid", "pseudo_2d_weighted")}
    consistent = case.pseudo_2d == "consistent"
    momentum, counts = [], []
    for t, folder, snapshot in samples:
        cells = run_outputs.read_cells(folder, case.nx, case.ny)
        p = cells.p * rho
        p_in = foam_io.read_patch_field(folder / "p", "inlet") * rho
        p_out = np.broadcast_to(foam_io.read_patch_field(folder / "p", "outlet") * rho, (case.nx,))
        eps, uy = cells.eps, cells.u[:, :, 1]
        particles = run_outputs.read_particles(snapshot, case.dem_dt)
        counts.append(len(particles))
        iy, ix = run_outputs.particle_cells(particles, case.nx, case.ny, case.width, case.height)
        count = np.zeros((case.ny, case.nx))
        np.add.at(count, (iy, ix), 1.0)
        gradient = _vertical_gradient(p, np.asarray(p_in, float), np.asarray(p_out, float), dy)
        u_out = np.broadcast_to(foam_io.read_patch_field(folder / "U", "outlet"), (case.nx, 3))[:, 1]
        eps_out = eps[-1]
        inflow = rho * case.inlet_velocity**2 * np.mean(1.0 / eps[0])  # u0 / eps at the inlet faces
        terms["pressure_drop"].append(float(np.mean(p_in) - np.mean(p_out)))
        terms["gas_weight"].append(rho * g * float(np.sum(eps)) * cell_volume / area)
        wall_cells = eps[:, 0] * uy[:, 0] + eps[:, -1] * uy[:, -1]
        terms["gas_wall_force"].append(-case.mu_gas * float(np.sum(wall_cells)) / (dx / 2) * dy * case.diameter / area)
        terms["gas_outflux"].append(rho * float(np.mean(eps_out * u_out**2)) - inflow)
        terms["pseudo_2d"].append(float(np.sum(gradient * ((1 - eps) * cell_volume - count * volume))) / area)
        # The gas's own balance: the drag it takes (each particle's times its
        # cell's 3D share with pseudo_2d consistent, physics.md 3.2b) and the
        # pressure force on the solid volume of its porosity.
        share = (kernels.pseudo_2d_weight(eps, cells.eps2d)[iy, ix] if consistent else np.ones(len(particles)))
        weighted = np.zeros((case.ny, case.nx))
        np.add.at(weighted, (iy, ix), share)
        terms["drag_on_gas"].append(float(np.sum(share * particles["drag_y"])) / area)
        terms["gas_pressure_on_solid"].append(float(np.sum(gradient * (1 - eps))) * cell_volume / area)
        terms["pseudo_2d_weighted"].append(float(np.sum(gradient * ((1 - eps) * cell_volume - weighted * volume)))
                                           / area)
        momentum.append((mass * float(np.sum(particles["vy"])) / area,
                         rho * float(np.sum(eps * uy)) * cell_volume / area))
    return terms, momentum, counts


def block_standard_error(values: np.ndarray, blocks: int = 10) -> float:
    """The standard error of the mean of a correlated series, from the
    spread of the means of `blocks` consecutive blocks (NaN with fewer than
    2 values per block)."""
    values = np.asarray(values, float)
    if values.size < 2 * blocks:
        return math.nan
    means = [b.mean() for b in np.array_split(values, blocks)]
    return float(np.std(means, ddof=1) / math.sqrt(blocks))


def check_riser_momentum(run_dir: Path, window_from: float = 0.5) -> dict:
    """The riser's vertical momentum balance over the written times from
    ``window_from`` of the run on (particle snapshots and gas fields at the
    same times), per area of the cross-section D d_p [Pa]:

        dp A + J = W_s + W_g - F_ws - F_wg + Phi_s + Phi_g + dP/dt

    dp the pressure drop inlet face to outlet face; W_s, W_g the solids'
    and the gas's weight; F_ws the walls' force on the particles (LIGGGHTS,
    averaged over each thermo interval), F_wg on the gas (mu eps du/dx at the
    side walls); Phi_s the momentum the particles take out at the top (those
    removed, fed back at rest), Phi_g the gas's out less in; dP/dt the
    change of the riser's momentum over the window; J = sum over cells of
    dp/dy ((1 - eps) V - n V_p): the pressure force the pseudo-2D model
    gives the mixture beyond -grad p (the gas feels eps grad p, the
    particles V_p grad p). dp is the mean over every gas step of the window
    (pcddFoam's log; the written times' mean when the log lacks it), its
    standard error from block means."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    area = case.width * case.diameter
    snapshots = {round(step * case.dem_dt, 9): path for step, path in run_outputs.complete_snapshots(run_dir)}
    end = max(snapshots) if snapshots else 0.0
    samples = []
    for t, folder in run_outputs.complete_field_times(run_dir):
        if t >= window_from * end - 1e-12 and round(t, 9) in snapshots:
            samples.append((t, folder, snapshots[round(t, 9)]))
    if len(samples) < 3:
        raise ValueError(f"{run_dir}: fewer than 3 times with both particles and gas written after "
                         f"{window_from * end:.4g} s (dump_every DEM steps must be cfd_write_every CFD steps)")
    terms, momentum, counts = _riser_momentum_terms(case, samples, area)
    mass, g = case.density * particle_volume(case.diameter), case.gravity
    t1, t2 = samples[0][0], samples[-1][0]
    thermo = run_outputs.thermo_table((run_dir / "dem" / "log.liggghts").read_text())
    # each row holds the mean over the thermo interval ending at it
    inside = (thermo["time"] > t1 + 1e-12) & (thermo["time"] <= t2 + 1e-12)
    # a run without wall_forces: the particles' wall friction is not known,
    # and the imbalance holds it
    wall = (sum(thermo[name][inside] for name in ("wall_fy_left", "wall_fy_right", "wall_fy_bottom"))
            if case.wall_forces else None)
    removed = run_outputs.removal_series(run_dir)
    out_window = (removed["time"] > t1) & (removed["time"] <= t2)
    means = {k: float(np.mean(v)) for k, v in terms.items()}
    balance = {
        "solids_weight": float(np.mean(counts)) * mass * g / area,  # the count at the sampled times
        "gas_weight": means["gas_weight"],
        "wall_friction_on_solids": -float(np.mean(wall)) / area if case.wall_forces else None,
        "wall_friction_on_gas": -means["gas_wall_force"],
        "solids_momentum_out": float(np.sum(removed["mass"][out_window] * removed["vy"][out_window])) / (t2 - t1) / area,
        "gas_momentum_out_less_in": means["gas_outflux"],
        "momentum_change": ((momentum[-1][0] + momentum[-1][1]) - (momentum[0][0] + momentum[0][1])) / (t2 - t1),
        "pseudo_2d_pressure_force": -means["pseudo_2d"],
    }
    carried = sum(value for value in balance.values() if value is not None)
    # the gas alone: dp A = W_g + F_wg + Phi_g + dP_g/dt + D_gas - J_g
    gas = {
        "gas_weight": means["gas_weight"], "wall_friction_on_gas": -means["gas_wall_force"],
        "gas_momentum_out_less_in": means["gas_outflux"],
        "gas_momentum_change": (momentum[-1][1] - momentum[0][1]) / (t2 - t1),
        "drag_taken_by_gas": means["drag_on_gas"],
        "pressure_force_on_solid_volume": -means["gas_pressure_on_solid"],
    }
    gas_sum = sum(gas.values())
    # The pressure drop of every gas step in the window (pcddFoam's table
    # of them), where the written times are a small sample of a quantity
    # that swings with the solids' acceleration; the balance uses it when
    # the run has it.
    gas_steps = foam_io.read_gas_steps(run_dir / "cfd")
    step_t, step_drop = gas_steps["time"], gas_steps.get("pressure_drop", np.zeros(0))
    in_window = (step_t > t1 + 1e-12) & (step_t <= t2 + 1e-12)
    every_step = float(step_drop[in_window].mean()) if in_window.any() else math.nan
    drop = every_step if math.isfinite(every_step) else means["pressure_drop"]
    return {
        "pseudo_2d": case.pseudo_2d,
        # the gas's terms (the drag it takes) swing with the pressure drop at
        # the same instants: its balance is over the written times
        "gas_balance": {**gas, "sum_of_terms": gas_sum,
                        "imbalance_over_pressure_drop": (means["pressure_drop"] - gas_sum) / means["pressure_drop"]},
        # the pseudo-2D pressure-force term with each particle counted as the
        # 3D particles it stands for: what is left of it with pseudo_2d consistent
        "pseudo_2d_pressure_force_weighted": -means["pseudo_2d_weighted"],
        "kind": "riser-momentum", "window": [t1, t2], "samples": len(samples),
        "wall_forces_measured": bool(case.wall_forces),
        "pressure_drop": drop,
        "pressure_drop_from": "every gas step (log)" if math.isfinite(every_step) else "the written times",
        "pressure_drop_written_times": means["pressure_drop"],
        "pressure_drop_std": float(np.std(terms["pressure_drop"])),
        "pressure_drop_steps": int(in_window.sum()),
        "pressure_drop_standard_error": block_standard_error(step_drop[in_window]) if in_window.any() else None,
        **balance, "sum_of_terms": carried,
        "imbalance_over_pressure_drop": (drop - carried) / drop,
        "series": {"time": [s[0] for s in samples], **terms},
    }


def janssen_exponent(case: RunCase, plug_height: float) -> float:
    """a = 2 mu_w K h / D of a plug of height h in a slot of width D (two
    walls), wall friction mu_w and Rankine's K = (1 - sin phi) / (1 + sin phi),
    tan phi the particles' friction."""
    mu = case.friction
    sin_phi = mu / math.sqrt(1.0 + mu * mu)
    return 2.0 * mu * (1.0 - sin_phi) / (1.0 + sin_phi) * plug_height / case.width


def janssen_wall_share(case: RunCase, plug_height: float) -> float:
    """Janssen's share of a resting plug's weight the side walls carry: a
    slot of width D (two walls), wall friction mu_w and Rankine's
    K = (1 - sin phi) / (1 + sin phi) with tan phi the particles' friction,
    1 - (1 - exp(-a)) / a with a = 2 mu_w K h / D. Lifted by the gas, a plug
    is held by the walls by at most this share more than its weight."""
    a = janssen_exponent(case, plug_height)
    return 1.0 - (1.0 - math.exp(-a)) / a if a > 0 else 0.0


def plug_onset(times, mean_vy, pressure_times, pressure_drop, start: float, moving: float) -> tuple[float, float]:
    """(time, pressure drop) when a plug first moves after ``start``: the first
    progress row whose mean upward particle velocity exceeds ``moving``
    [m/s], and the gas's pressure drop of that step. NaN if it never does."""
    times, mean_vy = np.asarray(times, float), np.asarray(mean_vy, float)
    after = np.nonzero((times > start) & (mean_vy > moving))[0]
    if not after.size:
        return math.nan, math.nan
    t = float(times[after[0]])
    return t, float(np.interp(t, pressure_times, pressure_drop))


def plug_breakout(times, mean_vy, pressure_times, pressure_drop, start: float,
                  plug_height: float) -> tuple[float, float, float]:
    """(time, pressure drop, time it has risen) of the peak pressure drop
    across a plug while it rises as a block: from ``start`` until its mean
    displacement (the integral of its mean velocity) first reaches its own
    height. A cohesive plug, once moving, is still held by the walls it
    clings to; the peak is the drop that tears it loose. The window ends
    at the run's end if the plug never rises that far."""
    times, mean_vy = np.asarray(times, float), np.asarray(mean_vy, float)
    pressure_times, pressure_drop = np.asarray(pressure_times, float), np.asarray(pressure_drop, float)
    after = times >= start
    t, v = times[after], mean_vy[after]
    if t.size < 2 or not math.isfinite(plug_height):
        return math.nan, math.nan, math.nan
    risen = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))))
    beyond = np.nonzero(risen >= plug_height)[0]
    end = float(t[beyond[0]]) if beyond.size else float(t[-1])
    window = (pressure_times >= start) & (pressure_times <= end)
    if not window.any():
        return math.nan, math.nan, end
    peak = int(np.argmax(np.where(window, pressure_drop, -np.inf)))
    return float(pressure_times[peak]), float(pressure_drop[peak]), end


def check_plug(run_dir: Path, moving_share: float = 0.01) -> dict:
    """The gas's pressure drop across a plug resting on the riser's bottom
    when the plug first moves (its mean velocity above ``moving_share`` of
    the particles' Stokes terminal velocity), in units of its buoyant weight
    per area, against 1 (a cohesionless plug, lifted by a body force: with
    both ends free the walls cannot hold it) and Janssen's upper bound
    1 + the walls' share of its weight at rest."""
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)
    thermo = run_outputs.thermo_table((run_dir / "dem" / "log.liggghts").read_text(errors="replace"))
    gas_steps = foam_io.read_gas_steps(run_dir / "cfd")
    step = gas_steps["time"]
    # the part the particles make: less the gas column's weight
    drop = gas_steps.get("pressure_drop", np.zeros(0)) - case.rho_gas * case.gravity * case.height
    weight = buoyant_weight_per_area(case)
    moving = moving_share * stokes_terminal_velocity(case)
    t, onset = plug_onset(thermo["time"], thermo["mean_vy"], step, drop, case.inlet_ramp_start, moving)
    # the plug at rest: its height from the snapshot nearest the ramp's start
    snapshots = run_outputs.complete_snapshots(run_dir)
    plug_height = math.nan
    if snapshots:
        _, path = min(snapshots, key=lambda item: abs(item[0] * case.dem_dt - case.inlet_ramp_start))
        y = run_outputs.read_particles(path, case.dem_dt)["y"]
        plug_height = float(np.quantile(y, 0.99) + case.diameter / 2)
    share = janssen_wall_share(case, plug_height) if math.isfinite(plug_height) else math.nan
    peak_t, peak, risen_t = plug_breakout(thermo["time"], thermo["mean_vy"], step, drop,
                                          case.inlet_ramp_start, plug_height)
    return {
        "kind": "plug", "drag": case.drag_choice.liggghts_words(), "hamaker": case.hamaker,
        "rolling_friction": case.rolling_friction, "friction": case.friction,
        "buoyant_weight_per_area": weight, "plug_height": plug_height, "aspect_ratio": plug_height / case.width,
        "moving_velocity": moving, "onset_time": t, "onset_velocity": float(inlet_velocity_at(case, t))
        if math.isfinite(t) else math.nan,
        "onset_pressure_drop": onset, "onset_over_weight": onset / weight,
        "breakout_time": peak_t, "breakout_pressure_drop": peak, "breakout_over_weight": peak / weight,
        "risen_one_height_time": risen_t,
        "janssen_a": janssen_exponent(case, plug_height) if math.isfinite(plug_height) else math.nan,
        "janssen_wall_share": share, "janssen_bound_over_weight": 1.0 + share,
        "series": {"time": thermo["time"].tolist(), "mean_vy": thermo["mean_vy"].tolist(),
                   "pressure_time": step[::10].tolist(), "pressure_drop": drop[::10].tolist()},
    }


CHECKS = {"settling": check_settling, "packed-bed": check_packed_bed, "fluidization": check_fluidization,
          "riser-momentum": check_riser_momentum, "plug": check_plug}


# --- figures and files ----------------------------------------------------------

def draw(result: dict, path: Path) -> Path:
    """The rung's figure: velocity against time (settling), pressure against
    time (packed bed), pressure drop against velocity (fluidization)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = result["series"]
    if result["kind"] == "packed-bed" and "row_pressure" in series:
        fig, (ax, profile) = plt.subplots(1, 2, figsize=(11.0, 4.2))
        _draw_bed_profile(profile, result)
    else:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
    if result["kind"] == "settling":
        t = np.array(series["time"]) * 1e3
        ax.plot(t, -np.array(series["velocity"]) * 1e3, lw=2.5, label=f"coupled run ({result['momentum_coupling']})")
        ax.plot(t, -np.array(series["law"]) * 1e3, "k--", label=f"{result['drag']} drag law, integrated")
        ax.axhline(-result["stokes_terminal"] * 1e3, color="C2", ls=":", label="Stokes terminal velocity")
        ax.axhline(-result["schiller_naumann_terminal"] * 1e3, color="C3", ls="-.",
                   label="Schiller-Naumann terminal velocity")
        ax.set(xlabel="time [ms]", ylabel="settling velocity [mm/s]",
               title=f"One particle settling in still gas: largest difference "
                     f"{100 * result['max_deviation_over_terminal']:.2f} % of v_t")
    elif result["kind"] == "packed-bed":
        t = np.array(series["time"]) * 1e3
        ax.plot(t, series["interior_gradient"], label="run: pressure gradient inside the bed")
        ax.axhline(result["ergun_gradient"], color="k", ls="--",
                   label=f"Ergun at eps = {result['interior_porosity']:.3f}, u = {1e3 * result['velocity']:.2g} mm/s")
        ax.axvline(result["averaged_from"] * 1e3, color="0.6", lw=0.8)
        ax.set(xlabel="time [ms]", ylabel="dp/dy less the gas weight [Pa/m]",
               title=f"Packed bed, {result['drag']} drag: {result['ratio_to_ergun']:.3f} x Ergun")
        ax.set_ylim(bottom=0)
    elif result["kind"] == "plug":
        t = np.array(series["pressure_time"]) * 1e3
        weight = result["buoyant_weight_per_area"]
        ax.plot(t, np.array(series["pressure_drop"]) / weight, label="pressure drop across the plug / its weight")
        twin = ax.twinx()
        twin.plot(np.array(series["time"]) * 1e3, np.array(series["mean_vy"]) * 1e3, color="C1",
                  label="plug's mean velocity")
        twin.set_ylabel("mean particle velocity [mm/s]")
        ax.axhline(1.0, color="k", ls="--", lw=1, label="its buoyant weight")
        ax.axhline(result["janssen_bound_over_weight"], color="C2", ls=":", label="Janssen's bound of the walls' hold")
        if math.isfinite(result["onset_time"]):
            ax.axvline(result["onset_time"] * 1e3, color="C3", lw=1,
                       label=f"first moves: {result['onset_over_weight']:.3f} x its weight")
        breakout = result.get("breakout_over_weight", math.nan)
        if math.isfinite(breakout):
            ax.plot(result["breakout_time"] * 1e3, breakout, "v", color="C4",
                    label=f"peak while rising one plug height: {breakout:.3f}")
        ax.set(xlabel="time [ms]", ylabel="pressure drop / buoyant weight per area",
               title=f"A plug lifted by the gas, H_a = {result['hamaker']:g} J, mu_r = {result['rolling_friction']:g}")
        # scaled to the plug's own peak: a cohesive plug's reaches several weights
        top = max([2.0, 1.2 * result["janssen_bound_over_weight"]] + ([1.15 * breakout] if math.isfinite(breakout) else []))
        ax.set_ylim(0, top)
        handles, labels = ax.get_legend_handles_labels()
        twin_handles, twin_labels = twin.get_legend_handles_labels()
        ax.legend(handles + twin_handles, labels + twin_labels, fontsize=7, loc="upper right")
    elif result["kind"] == "riser-momentum":
        names = ("solids_weight", "gas_weight", "wall_friction_on_solids", "wall_friction_on_gas",
                 "solids_momentum_out", "gas_momentum_out_less_in", "momentum_change", "pseudo_2d_pressure_force")
        values = [result[name] or 0.0 for name in names]
        ax.barh(range(len(names)), values, color=["C0" if v >= 0 else "C3" for v in values])
        ax.barh(len(names), result["sum_of_terms"], color="0.5")
        error = result.get("pressure_drop_standard_error")
        if error is None or not math.isfinite(error):
            error = result["pressure_drop_std"] / math.sqrt(result["samples"])
        ax.barh(len(names) + 1, result["pressure_drop"], xerr=error,
                color="k")
        ax.set_yticks(range(len(names) + 2), [n.replace("_", " ") for n in names] + ["sum of the terms", "pressure drop"])
        ax.axvline(0, color="k", lw=0.6)
        ax.set(xlabel="per area of the cross-section [Pa]",
               title=f"Riser momentum, t = {result['window'][0]:.3g}-{result['window'][1]:.3g} s\n"
                     f"imbalance {100 * result['imbalance_over_pressure_drop']:.1f} % of the pressure drop")
    else:
        u = np.array(series["velocity"]) * 1e3
        ramping = u > 0
        ax.plot(u[ramping], np.array(series["pressure_drop"])[ramping], "o-", ms=3, label="run")
        ax.axhline(result["buoyant_weight_per_area"], color="k", ls="--", label="buoyant weight per area")
        if math.isfinite(result["fixed_bed_slope"]):
            line = np.linspace(0, result["minimum_fluidization"] * 1e3, 2)
            ax.plot(line, result["fixed_bed_slope"] * line / 1e3, color="C1", ls=":", label="fixed-bed fit")
        for name, value, style in (("u_mf from the curve", result["minimum_fluidization"], "C1"),
                                   ("the drag law's own", result["law_minimum_fluidization"], "C4"),
                                   ("Wen & Yu", result["wen_yu_minimum_fluidization"], "C2"),
                                   ("Ergun at the bed's eps", result["ergun_minimum_fluidization"], "C3")):
            if value is not None and math.isfinite(value):
                ax.axvline(value * 1e3, color=style, lw=1, label=f"{name}: {value * 1e3:.2f} mm/s")
        ax.set(xlabel="superficial gas velocity [mm/s]", ylabel="pressure drop over the bed [Pa]",
               title=f"Fluidization curve, {result['drag']} drag, H_a = {result['hamaker']:g} J")
        ax.set_ylim(bottom=0)
    if result["kind"] not in ("riser-momentum", "plug"):
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _draw_bed_profile(ax, result: dict) -> None:
    """The last sampled time's pressure along the column (row means, less
    the gas column's weight, from the top of the figure's range) against
    the drag law's, integrated cell by cell from the same row down: where
    the two part is where the bed loses drag."""
    series = result["series"]
    y = np.array(series["row_height"])
    porosity = np.array(series["row_porosity"])
    held = np.nonzero(porosity < 0.999)[0]
    last = min(len(y) - 1, int(held[-1]) + 2) if held.size else len(y) - 1
    dy = y[1] - y[0]
    g = result["gas_weight_gradient"]
    measured = np.array(series["row_pressure"]) + g * y
    measured = measured[:last + 1] - measured[last]
    law = np.array(series["row_law_gradient"])[:last + 1] * dy
    # from row j's centre to the top row's: half of j, the rows between, half of the top
    integrated = np.array([law[j:].sum() - 0.5 * (law[j] + law[last]) for j in range(last + 1)])
    ax.plot(measured, y[:last + 1] * 1e3, "o-", ms=4, label="run: row pressure")
    ax.plot(integrated, y[:last + 1] * 1e3, "k--", label="the drag law, cell by cell")
    ax2 = ax.twiny()
    ax2.plot(porosity[:last + 1], y[:last + 1] * 1e3, color="C2", lw=1, alpha=0.7)
    ax2.set_xlabel("row porosity eps_3D (green)", color="C2")
    ax.set(xlabel="pressure above the top row's, less the gas weight [Pa]", ylabel="height [mm]",
           title=f"whole bed {result['ratio_to_law_cells']:.3f} x the law; "
                 f"surface loss {result['surface_loss_rows']:.2f} row")
    ax.legend(fontsize=8, loc="upper right")


def verify(kind: str, run_dir: Path, out: Path | None = None) -> list[Path]:
    """Run the check of ``kind`` on a run; write verification.json (the
    numbers, then the series they come from) and verification.png into
    ``out`` (default RUN_DIR/post)."""
    if kind not in CHECKS:
        raise ValueError(f"unknown verification {kind!r}; known: {', '.join(KINDS)}")
    result = CHECKS[kind](Path(run_dir))
    out = Path(out) if out is not None else Path(run_dir) / "post"
    out.mkdir(parents=True, exist_ok=True)
    numbers = {k: v for k, v in result.items() if k != "series"}
    json_path = out / "verification.json"
    write_text(json_path, json.dumps({**numbers, "series": result["series"]}, indent=1) + "\n")
    return [json_path, draw(result, out / "verification.png")]
