"""A run's inputs (SPEC.md 1-3): one typed parameter set with its defaults
(the study's case 1), the quantities that follow from them, and reading it
from a case's ``case.toml``. Its checks are in case_checks.py, the LIGGGHTS
input it makes in dem_input.py, the OpenFOAM case in foam_case.py."""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

from ..models import kernels
from . import dem_input
from .case_checks import case_problems, case_warnings
from .foam_case import CaseError, GasCase
from .liggghts_input import Material


@dataclass(frozen=True)
class RunCase:
    """Every input of a coupled run. Defaults: SPEC.md's case 1."""

    name: str = "case1"
    # riser and grid (SPEC.md 1)
    width: float = 2.5e-3
    height: float = 40e-3
    nx: int = 10
    ny: int = 160
    # particles and contacts (defaults: liggghts_input.Material, SPEC.md 1)
    diameter: float = Material.diameter
    density: float = Material.density
    kn: float = Material.kn
    kt: float = Material.kt
    restitution: float = Material.restitution
    friction: float = Material.friction
    rolling_friction: float = Material.rolling_friction  # mu_r of the cdt rolling resistance; 0: none
    n_particles: int = 8230
    packing_height: float = -1.0  # initial packing fills [packing_bottom, packing_height]; < 0: to the top
    packing_bottom: float = 0.0   # m, lower edge of the initial packing
    seed: int = 1
    # models
    hamaker: float = 1.0e-20      # J; 0 switches van der Waals off
    vdw_cutgap: float = -1.0      # m; < 0: d_p / 2
    drag_model: str = "pcdd"
    smoothing_factor: float = 2.5  # h = factor * d_p
    # lambda of the PCDD porosity: < 0 calibrated on the initial packing
    # (the bed's solid fraction over the whole riser); a value: as given
    # (a bed that does not fill the riser: the riser's calibrated value)
    pcdd_lambda: float = -1.0
    # virtual particles of the PCDD sums: mirror images across the side
    # walls (default), also the bottom (walls+bottom), or none
    mirror: str = "walls"
    inlet_vdw: bool = False        # van der Waals attraction from the inlet plane y = 0 too
    # how a particle exchanges momentum with the gas cells: cell (its own
    # cell both ways), bilinear (four cell centres, the same weights both
    # ways), wallNodes (older runs only: U towards zero at the walls while
    # the reaction goes whole into the cell: the wall gas runs ahead)
    coupling_weights: str = "cell"
    volume_ramp_steps: int = 50    # CFD steps over which a fed or removed particle's volume comes or goes
    # how the gas takes the particles' drag: semi-implicit (-Fp - K (U - U^n),
    # K the drag linearised per cell: stable in dense cells) or explicit
    # (-Fp: unstable once dt K / (rho_g eps) exceeds about 1)
    drag_coupling: str = "semi-implicit"
    # the continuity equation's d(eps)/dt: conserving (the riser's gas volume
    # changes only by solid coming in or going out) or mapped (as the 3D
    # porosity changes: moving particles then pulse the pressure)
    continuity_volume: str = "conserving"
    # the pressure corrections: direct (to round-off, one CFD rank), PCG
    # (to the gas case's p_tolerance), auto (direct on one rank, PCG on more)
    pressure_solver: str = "auto"
    # two-way: the gas takes the particles' drag back; one-way: the
    # particles feel the gas and the gas no drag (verification: a particle
    # settling in gas that stays at rest)
    momentum_coupling: str = "two-way"
    eps_min: float = 0.45
    # gas
    inlet_velocity: float = 1.7
    # the inlet's superficial velocity: 0 until inlet_ramp_start, then rising
    # linearly to inlet_velocity over inlet_ramp_time (0: at once); a bed
    # settles, then a fluidization curve
    inlet_ramp_start: float = 0.0  # s
    inlet_ramp_time: float = 0.0   # s
    rho_gas: float = 1.28
    mu_gas: float = 1.7e-5
    gravity: float = 9.81
    # time
    dem_dt: float = 2.5e-7
    cfd_dt: float = 2.0e-6
    end_time: float = 0.625
    # outlet and feed (SPEC.md 2)
    # refill: every particle leaving is fed back; rate: also feed_rate more
    # per CFD step until feed_target; closed: a top wall, nothing leaves
    feed_mode: str = "refill"
    feed_rate: int = 1             # particles per CFD step (rate mode)
    feed_target: int = 9600        # rate mode: particles to reach
    feed_zone_height: float = -1.0  # m; fed particles take the lowest free places below it; < 0: the whole riser
    feed_velocity: float = 0.0     # m/s, vertical velocity of fed particles (SPEC.md 2: at rest)
    flux_window: float = 0.01      # s, G_s window
    # DEM steps a particle above the outlet may wait to be removed (and fed
    # back) at LIGGGHTS's next re-neighbouring, one every few tens of steps
    # in a riser, instead of forcing one (each costs every neighbour list a
    # build): 50 steps = 12.5 us, against a residence time of tens of ms.
    # 0: removed at the next step.
    outlet_wait: int = 50
    # output and running
    thermo_every: int = 800        # DEM steps between progress lines
    dump_every: int = 8000         # DEM steps between particle dumps; 0: none
    cfd_write_every: int = 1000    # CFD steps between OpenFOAM writes (and cell-field VTK files)
    probe_height: float = 0.015125  # m, row of porosity probes (SPEC.md 4 H)
    probe_every: int = 10          # CFD steps between probe rows; 0: none
    # the side walls' and the bottom's vertical force on the particles,
    # averaged over each thermo interval, in the progress columns (a
    # momentum balance of the riser: liggfoam verify riser-momentum)
    wall_forces: bool = False
    checkpoint_every: float = 0.0  # s of simulated time between checkpoints; 0: none
    dem_ranks: int = 1
    cfd_ranks: int = 1
    timeout: float = 120.0         # s, longest wait for the other code
    # lockstep: the DEM waits for the gas of each CFD step (SPEC.md 3.5);
    # overlapped: both codes run at once, the gas lagging one CFD step
    coupling_schedule: str = "lockstep"
    # numerical guards: the run stops when one is exceeded (naming the step,
    # the cell or particle, and the value)
    max_courant: float = 1.0        # gas Courant number u dt / dx of any cell
    max_particle_cfl: float = 0.2   # |v| dem_dt / d_p of any particle at an exchange
    max_overlap: float = 0.5        # contact overlap / mean diameter of any pair (every exchange)

    # --- derived ---
    @property
    def interval(self) -> int:
        return int(round(self.cfd_dt / self.dem_dt))

    @property
    def checkpoint_exchanges(self) -> int:
        """Exchanges (CFD steps) between checkpoints; 0: none."""
        return int(round(self.checkpoint_every / self.cfd_dt)) if self.checkpoint_every else 0

    @property
    def dem_steps(self) -> int:
        return int(round(self.end_time / self.dem_dt))

    @property
    def material(self) -> Material:
        return Material(self.diameter, self.density, self.kn, self.kt, self.restitution, self.friction,
                        self.rolling_friction)

    def checkpoint_steps(self) -> list[int]:
        """DEM steps of the periodic checkpoints (the run's end included)."""
        every = self.checkpoint_exchanges * self.interval
        return list(range(every, self.dem_steps, every)) + [self.dem_steps] if every else []

    def initial_packing(self):
        """The particles' centres at t = 0: random, non-overlapping, reproducible by the seed."""
        fill = self.packing_height if self.packing_height > 0 else self.height
        x, y = kernels.random_packing(self.n_particles, self.width, fill - self.packing_bottom, self.diameter,
                                      self.seed)
        return x, y + self.packing_bottom

    def problems(self) -> list[str]:
        """Every problem of these inputs, one line each (case_checks.py)."""
        return case_problems(self)

    def warnings(self) -> list[str]:
        """What may run but should make a user look twice (case_checks.py)."""
        return case_warnings(self)

    def validate(self) -> None:
        issues = self.problems()
        if issues:
            raise CaseError.listing(f"case {self.name!r}", issues)

    # --- what the codes get ---
    def gas_case(self) -> GasCase:
        steps = int(round(self.end_time / self.cfd_dt))
        return GasCase(width=self.width, height=self.height, thickness=self.diameter, nx=self.nx, ny=self.ny,
                       inlet_velocity=self.inlet_velocity, rho_gas=self.rho_gas, mu_gas=self.mu_gas,
                       gravity=self.gravity, delta_t=self.cfd_dt, end_time=steps * self.cfd_dt,
                       write_interval=self.cfd_write_every, dem_delta_t=self.dem_dt, eps_min=self.eps_min,
                       p_tolerance=1e-10, ranks=self.cfd_ranks, probe_height=self.probe_height,
                       probe_every=self.probe_every, max_courant=self.max_courant,
                       max_particle_cfl=self.max_particle_cfl, checkpoint_every=self.checkpoint_exchanges,
                       coupling_weights=self.coupling_weights, volume_ramp_steps=self.volume_ramp_steps,
                       drag_coupling=self.drag_coupling, continuity_volume=self.continuity_volume,
                       pressure_solver=self.pressure_solver, momentum_coupling=self.momentum_coupling,
                       inlet_ramp_start=self.inlet_ramp_start, inlet_ramp_time=self.inlet_ramp_time)

    def liggghts_input(self, address: str) -> str:
        """The LIGGGHTS input of a run from the initial packing (dem_input.py)."""
        return dem_input.new_run(self, address)

    def resumed_liggghts_input(self, address: str, restart_file: str) -> str:
        """The LIGGGHTS input that continues a run from a restart file (dem_input.py)."""
        return dem_input.resumed_run(self, address, restart_file)


def load_case(path: Path, overrides: dict | None = None, *, overrides_from: str = "the overrides") -> RunCase:
    """A RunCase from CASE_DIR/case.toml (or a .toml file) and `overrides`
    (their problems say they came from `overrides_from`, e.g. "--set");
    every problem at once, named by the file's path."""
    path = Path(path)
    toml = path / "case.toml" if path.is_dir() else path
    if not toml.is_file():
        raise CaseError(f"{toml}: no such case file")
    try:
        with open(toml, "rb") as f:
            values = tomllib.load(f)
    except tomllib.TOMLDecodeError as error:
        raise CaseError(f"{toml}: not valid TOML: {error}") from None
    except OSError as error:
        raise CaseError(f"{toml}: cannot be read: {error.strerror}") from None
    except UnicodeDecodeError as error:
        raise CaseError(f"{toml}: cannot be read: not UTF-8 text (byte {error.start})") from None
    overrides = dict(overrides or {})
    values.update(overrides)
    known = {f.name: f for f in fields(RunCase)}

    def origin(key: str) -> str:
        return f" (from {overrides_from})" if key in overrides else ""

    problems = [f"{key}: unknown key{origin(key)}{_did_you_mean(key, known)}"
                for key in sorted(set(values) - set(known))]
    if problems:
        raise CaseError(f"{CaseError.listing(toml, problems)}\nknown keys: {', '.join(sorted(known))}")
    for key, value in values.items():
        if known[key].type in ("float",) and isinstance(value, int) and not isinstance(value, bool):
            values[key] = float(value)
    values.setdefault("name", toml.parent.name)
    case = RunCase(**values)
    problems = case.problems()
    if problems:
        raise CaseError.listing(toml, [line + origin(line.split(":")[0]) for line in problems])
    return case


def _did_you_mean(key: str, known) -> str:
    close = difflib.get_close_matches(key, list(known), n=1)
    return f"; did you mean {close[0]}?" if close else ""
