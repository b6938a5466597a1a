"""The checks of a case's inputs, every problem reported at once: each value
on its own (type, sign, range), the words of the options, then the values
together (steps that fit each other, the contact resolved, a packing that
can be placed, the probes inside the riser)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..models import contact, drag, kernels
from ..coupling import protocol
from .foam_case import GAS_WORD_CHOICES, coupling_option_problems, word_problems
from ..base.mpi import LAUNCHERS

if TYPE_CHECKING:
    from .case import RunCase

FEED_MODES = ("refill", "rate", "closed")
PACKINGS = ("random", "lattice")
#: The particle side's keys that take one of a set of words, and the words
#: (the gas side's: foam_case.GAS_WORD_CHOICES).
DEM_WORD_CHOICES = {"drag_law": tuple(drag.LAWS), "drag_porosity": tuple(drag.POROSITIES),
                    "drag_correction": tuple(drag.CORRECTIONS), "packing": PACKINGS, "feed_mode": FEED_MODES,
                    "mirror": tuple(kernels.MIRRORS), "coupling_schedule": tuple(protocol.SCHEDULES)}
#: ... and the run's.
DUMP_FORMATS = ("hdf5", "text")
RUN_WORD_CHOICES = {"mpi_launcher": tuple(LAUNCHERS), "dump_format": DUMP_FORMATS}
WORD_CHOICES = {**DEM_WORD_CHOICES, **GAS_WORD_CHOICES, **RUN_WORD_CHOICES}


def case_problems(case: RunCase) -> list[str]:
    """Every problem of the case's inputs, one line each; [] if none. The
    values together are checked once each value is right on its own."""
    out = _value_problems(case) + _option_problems(case)
    return out or _consistency_problems(case)


def case_warnings(case: RunCase) -> list[str]:
    """Inputs that run but are outside what the models are meant for."""
    out = []
    dx, dy = case.width / case.nx, case.height / case.ny
    if min(dx, dy) < 3 * case.diameter:
        out.append(f"nx, ny: cells of {dx * 1e3:.3g} x {dy * 1e3:.3g} mm are {min(dx, dy) / case.diameter:.2g} "
                   "particle diameters across; volume averaging (PAF porosity, cell drag) wants about 3 or more")
    return out


def _number(v) -> bool:
    """A finite number (true and false are not numbers, though Python counts them as 1 and 0)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _value_problems(case: RunCase) -> list[str]:
    out = []
    positive = ("width", "height", "diameter", "density", "kn", "kt", "rho_gas", "mu_gas",
                "dem_dt", "cfd_dt", "end_time", "smoothing_factor", "flux_window", "timeout",
                "max_courant", "max_particle_cfl", "max_overlap")
    for name in positive:
        v = getattr(case, name)
        if not (_number(v) and v > 0):
            out.append(f"{name}: must be a positive number, got {v!r}")
    for name in ("nx", "ny", "n_particles", "seed", "thermo_every", "cfd_write_every", "dem_ranks",
                 "cfd_ranks", "feed_rate", "feed_target"):
        v = getattr(case, name)
        if not (_whole(v) and v >= 1):
            out.append(f"{name}: must be a whole number >= 1, got {v!r}")
    for name in ("dump_every", "probe_every"):
        v = getattr(case, name)
        if not (_whole(v) and v >= 0):
            out.append(f"{name}: must be a whole number >= 0 (0: none), got {v!r}")
    if not (_whole(case.outlet_wait) and case.outlet_wait >= 0):
        out.append(f"outlet_wait: must be a whole number of DEM steps >= 0 (0: removed at the next step), "
                   f"got {case.outlet_wait!r}")
    if not (_number(case.checkpoint_every) and case.checkpoint_every >= 0):
        out.append(f"checkpoint_every: must be a number of seconds >= 0 (0: none), got {case.checkpoint_every!r}")
    for name in ("inlet_velocity", "gravity", "hamaker", "feed_velocity"):
        v = getattr(case, name)
        if not _number(v):
            out.append(f"{name}: must be a finite number, got {v!r}")
    if _number(case.hamaker) and case.hamaker < 0:
        out.append(f"hamaker: must be >= 0 (0 switches vdW off), got {case.hamaker}")
    if _number(case.vdw_cutgap) and _number(case.diameter) and not (
            _number(case.vdw_h0) and 0 < case.vdw_h0 < case.vdw_cut_off_gap):
        out.append(f"vdw_h0: must be a length > 0 below the cut-off gap ({case.vdw_cut_off_gap!r} m), "
                   f"got {case.vdw_h0!r}")
    if not (_number(case.restitution) and 0 < case.restitution <= 1):
        out.append(f"restitution: must lie in (0, 1], got {case.restitution!r}")
    for name in ("friction", "rolling_friction"):
        if not (_number(getattr(case, name)) and getattr(case, name) >= 0):
            out.append(f"{name}: must be a number >= 0, got {getattr(case, name)!r}")
    if not (_number(case.eps_min) and 0 < case.eps_min < 1):
        out.append(f"eps_min: must lie in (0, 1), got {case.eps_min!r}")
    for name in ("average_from", "backmixing_height"):
        if not (_number(getattr(case, name)) and getattr(case, name) >= 0):
            out.append(f"{name}: must be a number >= 0, got {getattr(case, name)!r}")
    if not (case.budget_dense_eps < case.budget_dilute_eps):
        out.append(f"budget_dense_eps: must be below budget_dilute_eps ({case.budget_dilute_eps!r}), "
                   f"got {case.budget_dense_eps!r}")
    for name in ("dense_eps", "slug_extent", "budget_dense_eps", "budget_dilute_eps"):
        if not (_number(getattr(case, name)) and 0 < getattr(case, name) < 1):
            out.append(f"{name}: must lie in (0, 1), got {getattr(case, name)!r}")
    for name in ("packing_height", "vdw_cutgap", "feed_zone_height", "probe_height", "pcdd_lambda",
                 "solid_fraction"):
        if not _number(getattr(case, name)):
            out.append(f"{name}: must be a number (negative: the default), got {getattr(case, name)!r}")
    return out


def _option_problems(case: RunCase) -> list[str]:
    out = []
    if case.drag_model and case.drag_model not in drag.ALIASES:
        out.append(f"drag_model: must be one of {', '.join(drag.ALIASES)} (older names), or empty, "
                   f"got {case.drag_model!r}")
    elif case.drag_model:
        out.append(f"drag_model: {case.drag_model!r} is an older name of a whole drag choice; it conflicts with "
                   + ", ".join(case.drag_alias_conflicts()))
    out += word_problems(case, {**DEM_WORD_CHOICES, **RUN_WORD_CHOICES})
    if not (_number(case.drag_correction_factor) and case.drag_correction_factor > 0):
        out.append(f"drag_correction_factor: must be a number > 0, got {case.drag_correction_factor!r}")
    if not _number(case.drag_filter_size):
        out.append(f"drag_filter_size: must be a number (negative: the cell's), got {case.drag_filter_size!r}")
    for name in ("inlet_vdw", "wall_forces"):
        if not isinstance(getattr(case, name), bool):
            out.append(f"{name}: must be true or false, got {getattr(case, name)!r}")
    out += coupling_option_problems(case, case.cfd_ranks)
    return out


def _consistency_problems(case: RunCase) -> list[str]:
    out = []
    ratio = case.cfd_dt / case.dem_dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
        out.append(f"cfd_dt: {case.cfd_dt} s is not a whole multiple of dem_dt {case.dem_dt} s")
    if round(case.end_time / case.cfd_dt) < 1:
        out.append(f"end_time: {case.end_time} s is shorter than one CFD step ({case.cfd_dt} s)")
    elif abs(case.end_time / case.cfd_dt - round(case.end_time / case.cfd_dt)) > 1e-6:
        out.append(f"end_time: {case.end_time} s is not a whole number of CFD steps of {case.cfd_dt} s")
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
    bottom = case.packing_bottom if _number(case.packing_bottom) and 0 <= case.packing_bottom < fill else 0.0
    solid = case.n_particles * math.pi * case.diameter**2 / 4 / (case.width * (fill - bottom))
    if solid > 0.5 and case.packing == "random":
        out.append(f"n_particles: {case.n_particles} discs cover {solid:.0%} of the packing region; "
                   "random packing cannot place more than about 50 %")
    if case.packing_height > case.height:
        out.append(f"packing_height: {case.packing_height} m is above the riser height {case.height} m")
    if _number(case.pcdd_lambda) and case.pcdd_lambda == 0:
        out.append("pcdd_lambda: must be > 0 (a given lambda) or < 0 (calibrated), got 0")
    if not (_number(case.packing_bottom) and 0 <= case.packing_bottom < fill - case.diameter):
        out.append(f"packing_bottom: must be a number >= 0 at least a diameter below the packing's top "
                   f"({fill} m), got {case.packing_bottom!r}")
    half_cell = case.height / case.ny / 2
    if case.probe_every and not half_cell <= case.probe_height <= case.height - half_cell:
        out.append(f"probe_height: {case.probe_height} m is not inside the riser (0, {case.height}) "
                   "by half a cell")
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
    if not (_number(case.solid_fraction) and case.solid_fraction != 0 and case.solid_fraction < 0.5):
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
