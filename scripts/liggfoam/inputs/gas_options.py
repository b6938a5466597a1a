"""The gas side's choices (the words pcddFoam's options take, by their case
keys) and the relations between them and the rest of a case. The key table
(case.RunCase) gives each key its words; the gas case's dictionary writes a
word in pcddFoam's spelling by one rule (foam_case.foam_name)."""

from __future__ import annotations

from ..models import kernels

#: How a particle exchanges momentum with the gas cells (pcddFoam's
#: couplingWeights family; the reference kernels' names).
COUPLING_WEIGHTS = tuple(kernels.COUPLING_WEIGHTS)
#: Schemes coupling_weights took once and takes no more: a run made with one
#: is refused (it cannot be resumed or branched) with why it went.
RETIRED_COUPLING_WEIGHTS = {
    "wallNodes": "the older scheme (the gas towards zero at the walls, the reaction whole into the cell) made "
                 "the wall cells' gas run ahead of the core; it was retired: a run made with it cannot be resumed "
                 "or branched (give cell or bilinear to a new run)"}
#: How the gas takes the particles' drag (pcddFoam's dragCoupling).
DRAG_COUPLINGS = ("semi-implicit", "explicit")
#: Whether the gas takes the particles' drag back (pcddFoam's momentumCoupling).
MOMENTUM_COUPLINGS = ("two-way", "one-way")
#: The continuity equation's d(eps)/dt (pcddFoam's continuityVolume).
CONTINUITY_VOLUMES = ("conserving", "mapped")
#: How much of the slab's drag the gas takes (pcddFoam's pseudo2d,
#: physics.md 3.2b): the study's reading (all of it) or consistent (each
#: cell's times (1 - eps_3D) / ((2/3)(1 - eps_2D))).
PSEUDO_2D_READINGS = ("study", "consistent")
#: The riser's ends: open (the gas in at the bottom, out at the top,
#: physics.md 2) or periodic (y periodic, the gas driven by a mean pressure
#: gradient holding u0: pcddFoam's meanFlowDrive).
RISERS = ("open", "periodic")
#: The pressure corrections' solver: direct (pcddFoam's banded LDL^T,
#: to round-off, one rank), PCG (to p_tolerance, any rank count), auto
#: (direct on one rank, PCG on more).
PRESSURE_SOLVERS = ("auto", "direct", "PCG")
#: Where a standalone gas case's particles come from: none, a particle file
#: or a series of them (a coupled run's come from LIGGGHTS).
PARTICLE_SOURCES = ("none", "file", "series")


def pressure_solver_problems(pressure_solver: str, riser: str, cfd_ranks) -> list[str]:
    """The direct solver where it cannot go (shared by a coupled run's
    inputs and the gas case alone)."""
    if pressure_solver != "direct":
        return []
    if isinstance(cfd_ranks, int) and cfd_ranks > 1:
        return [f"pressure_solver: direct solves one rank's matrix; with {cfd_ranks} CFD ranks use PCG or auto"]
    if riser == "periodic":
        return ["pressure_solver: direct solves a banded matrix; a periodic riser's couples its ends: "
                "use PCG or auto"]
    return []


def step_problems(cfd_dt: float, dem_dt: float) -> list[str]:
    """A CFD step that is not a whole number of DEM steps (one exchange
    each), for a coupled run's inputs and the gas case alone."""
    ratio = cfd_dt / dem_dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
        return [f"cfd_dt: {cfd_dt} s is not a whole multiple of dem_dt {dem_dt} s"]
    return []


def probe_problems(probe_every: int, probe_height: float, height: float, ny: int) -> list[str]:
    """Porosity probes (when on) whose row is not inside the riser by half a
    cell, for a coupled run's inputs and the gas case alone."""
    half_cell = height / ny / 2
    if probe_every and not half_cell <= probe_height <= height - half_cell:
        return [f"probe_height: {probe_height} m is not inside the riser (0, {height}) by half a cell"]
    return []


def uses_direct_solver(pressure_solver: str, riser: str, cfd_ranks: int) -> bool:
    """Whether the pressure corrections go to the direct solver (auto: on
    one rank of an open riser)."""
    return pressure_solver == "direct" or (pressure_solver == "auto" and cfd_ranks == 1 and riser != "periodic")
