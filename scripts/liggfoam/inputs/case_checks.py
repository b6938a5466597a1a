"""The checks of a case's inputs, every problem reported at once: each value
on its own by its key's rule in the key table (key_rules), the older drag
name, then the values together (steps that fit each other, the contact
resolved, a packing that can be placed, the probes inside the riser)."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import TYPE_CHECKING

from ..models import contact
from .gas_options import pressure_solver_problems, probe_problems, step_problems

if TYPE_CHECKING:
    from .case import RunCase


def case_problems(case: RunCase) -> list[str]:
    """Every problem of the case's inputs, one line each; [] if none. The
    values together are checked once each value is right on its own."""
    out = _value_problems(case)
    return out or _option_problems(case) or _consistency_problems(case)


def case_warnings(case: RunCase) -> list[str]:
    """Inputs that run but are outside what the models are meant for."""
    out = []
    dx, dy = case.width / case.nx, case.height / case.ny
    if min(dx, dy) < 3 * case.diameter:
        out.append(f"nx, ny: cells of {dx * 1e3:.3g} x {dy * 1e3:.3g} mm are {min(dx, dy) / case.diameter:.2g} "
                   "particle diameters across; volume averaging (PAF porosity, cell drag) wants about 3 or more")
    return out


def _value_problems(case: RunCase) -> list[str]:
    """Each key's value by its rule (key_rules), in the table's order."""
    out = []
    for key in fields(case):
        out += key.metadata["allowed"].problems(key.name, getattr(case, key.name))
    return out


def _option_problems(case: RunCase) -> list[str]:
    out = []
    if case.drag_model:
        out.append(f"drag_model: {case.drag_model!r} is an older name of a whole drag choice; it conflicts with "
                   + ", ".join(case.drag_alias_conflicts()))
    return out + pressure_solver_problems(case.pressure_solver, case.riser, case.cfd_ranks)


def _consistency_problems(case: RunCase) -> list[str]:
    out = step_problems(case.cfd_dt, case.dem_dt)
    if round(case.end_time / case.cfd_dt) < 1:
        out.append(f"end_time: {case.end_time} s is shorter than one CFD step ({case.cfd_dt} s)")
    elif abs(case.end_time / case.cfd_dt - round(case.end_time / case.cfd_dt)) > 1e-6:
        out.append(f"end_time: {case.end_time} s is not a whole number of CFD steps of {case.cfd_dt} s")
    if case.vdw_h0 >= case.vdw_cut_off_gap:
        out.append(f"vdw_h0: {case.vdw_h0!r} m is not below the cut-off gap ({case.vdw_cut_off_gap!r} m)")
    if not case.budget_dense_eps < case.budget_dilute_eps:
        out.append(f"budget_dense_eps: must be below budget_dilute_eps ({case.budget_dilute_eps!r}), "
                   f"got {case.budget_dense_eps!r}")
    if case.checkpoint_every and abs(case.checkpoint_every / case.cfd_dt
                                     - round(case.checkpoint_every / case.cfd_dt)) > 1e-6:
        out.append(f"checkpoint_every: {case.checkpoint_every} s is not a whole number of CFD steps of "
                   f"{case.cfd_dt} s")
    for name in ("thermo_every", "dump_every"):
        if case.interval >= 1 and getattr(case, name) % case.interval:  # (no interval: reported above)
            out.append(f"{name}: {getattr(case, name)} DEM steps is not a multiple of the exchange "
                       f"interval ({case.interval} DEM steps)")
    # Contact time against the DEM step (at least 10 steps per contact).
    t_c = contact.contact_time(case.kn, case.material.mass / 2)  # undamped: the shortest
    if t_c < 10 * case.dem_dt:
        out.append(f"dem_dt: {case.dem_dt} s gives {t_c / case.dem_dt:.1f} steps per contact "
                   f"(contact time {t_c:.3g} s); at least 10 are needed")
    fill = case.packing_height if case.packing_height > 0 else case.height
    bottom = case.packing_bottom if case.packing_bottom < fill else 0.0
    solid = case.n_particles * math.pi * case.diameter**2 / 4 / (case.width * (fill - bottom))
    if solid > 0.5 and case.packing == "random":
        out.append(f"n_particles: {case.n_particles} discs cover {solid:.0%} of the packing region; "
                   "random packing cannot place more than about 50 %")
    if case.packing_height > case.height:
        out.append(f"packing_height: {case.packing_height} m is above the riser height {case.height} m")
    if not case.packing_bottom < fill - case.diameter:
        out.append(f"packing_bottom: {case.packing_bottom!r} m is not at least a diameter below the packing's "
                   f"top ({fill} m)")
    out += probe_problems(case.probe_every, case.probe_height, case.height, case.ny)
    if case.feed_zone_height > 0 and case.feed_zone_height < case.diameter:
        out.append(f"feed_zone_height: {case.feed_zone_height} m is lower than a particle")
    if case.feed_zone_height > case.height:
        out.append(f"feed_zone_height: {case.feed_zone_height} m is above the riser's top ({case.height} m)")
    for name in ("width", "height"):
        if getattr(case, name) <= case.diameter:
            out.append(f"{name}: {getattr(case, name)} m is not wider than a particle ({case.diameter} m)")
    if case.cfd_ranks > case.ny:
        out.append(f"cfd_ranks: {case.cfd_ranks} ranks cannot share {case.ny} cell rows")
    if case.feed_mode == "rate" and case.feed_target < case.n_particles:
        out.append(f"feed_target: {case.feed_target} is below the initial {case.n_particles} particles")
    if case.riser == "periodic":
        out += _periodic_problems(case)
    return out


def _periodic_problems(case: RunCase) -> list[str]:
    """What a periodic riser (no feed, no outlet, y periodic) cannot take."""
    out = []
    if not (case.solid_fraction != 0 and case.solid_fraction < 0.5):
        out.append(f"solid_fraction: must be a number in (0, 0.5) (< 0: case 1's), got {case.solid_fraction!r}")
    elif case.n_particles != case.periodic_inventory():
        out.append(f"n_particles: a periodic riser's inventory comes from solid_fraction "
                   f"({case.periodic_inventory()} particles here); give that instead")
    if case.feed_mode != "refill":
        out.append(f"feed_mode: a periodic riser has no feed and no outlet, got {case.feed_mode!r}")
    if case.mirror == "walls+bottom":
        out.append("mirror: a periodic riser has no bottom wall: walls or none")
    if case.inlet_vdw:
        out.append("inlet_vdw: a periodic riser has no inlet plane")
    if case.dem_ranks != 1:
        out.append(f"dem_ranks: a periodic riser runs LIGGGHTS on one rank (the PCDD sums make their own "
                   f"images across the seam), got {case.dem_ranks}")
    reach = 3 * case.smoothing_factor * case.diameter
    if case.height < 4 * reach:
        out.append(f"height: a period of {case.height} m is shorter than four PCDD kernel reaches "
                   f"({4 * reach:.3g} m): a particle would meet its own image")
    return out
