"""A run's inputs (physics.md 1-3): one typed parameter set with its defaults
(the study's case 1), the quantities that follow from them, and reading it
from a case's ``case.toml``. Its checks are in case_checks.py, the LIGGGHTS
input it makes in dem_input.py, the OpenFOAM case in foam_case.py."""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

from ..base.errors import CaseError
from ..base.mpi import LAUNCHERS
from ..coupling import protocol
from ..models import drag, kernels
from . import dem_input, gas_options
from .case_checks import case_problems, case_warnings
from .key_rules import (FINITE, FRACTION, POSITIVE, SWITCH, TEXT, WHOLE_POSITIVE, Allowed, at_least_zero,
                        negative_for, nonzero_for, one_of, up_to_one, whole_or_zero)
from .liggghts_pieces import Material


#: The keys a checkpoint's state fixes, and why: a run branched from a
#: checkpoint (liggfoam branch) may change every other key.
CHECKPOINT_FIXED_KEYS = {
    **dict.fromkeys(("riser", "width", "height", "nx", "ny"), "the checkpoint's mesh and box"),
    **dict.fromkeys(("diameter", "density"), "the checkpoint's particles"),
    **dict.fromkeys(("n_particles", "solid_fraction", "packing", "packing_height", "packing_bottom", "seed"),
                    "the initial packing, long since evolved"),
    **dict.fromkeys(("dem_dt", "cfd_dt"), "the checkpoint's steps and times"),
    "cfd_ranks": "the gas case's decomposition",
    **dict.fromkeys(("feed_mode", "flux_window"), "the state fix riser/feed keeps in the restart file"),
}


#: Where a key goes: the LIGGGHTS input, the gas case's dictionary
#: (system/caseParameters), both, the launcher alone (how the codes are
#: started and their outputs kept) or the statistics of liggfoam post.
DEM, GAS, DEM_AND_GAS, LAUNCHER, POST = ("dem",), ("gas",), ("dem", "gas"), ("launcher",), ("post",)


def _key(goes_to: tuple[str, ...], default, unit: str, allowed: Allowed, meaning: str):
    """A case key: where it goes, its default, its unit ('-' for a count,
    a word or a switch), the values it takes (key_rules) and what it
    means; `liggfoam keys` prints them, the case checks apply `allowed`,
    and tests/test_case_keys.py checks the inputs follow `goes_to`."""
    return field(default=default, metadata={"goes_to": goes_to, "unit": unit, "allowed": allowed,
                                            "meaning": meaning})


@dataclass(frozen=True)
class RunCase:
    """Every input of a coupled run. Defaults: the study's case 1."""

    name: str = _key(LAUNCHER, "case1", "-", TEXT,
                     "the case's name (default: its folder's)")
    # riser and grid
    riser: str = _key(DEM_AND_GAS, "open", "-", one_of(gas_options.RISERS),
                      "open (the gas in at the bottom and out at the top, the solids fed back: physics.md 2) or "
                      "periodic (y periodic: a developed riser of a fixed inventory, the gas driven by a mean "
                      "pressure gradient holding u0)")
    width: float = _key(DEM_AND_GAS, 2.5e-3, "m", POSITIVE, "riser width D")
    height: float = _key(DEM_AND_GAS, 40e-3, "m", POSITIVE, "riser height L")
    nx: int = _key(DEM_AND_GAS, 10, "-", WHOLE_POSITIVE, "gas cells across the riser")
    ny: int = _key(DEM_AND_GAS, 160, "-", WHOLE_POSITIVE, "gas cells along the riser")
    # particles and contacts (defaults: liggghts_pieces.Material)
    diameter: float = _key(DEM_AND_GAS, Material.diameter, "m", POSITIVE,
                           "particle diameter d_p (also the slab's thickness)")
    density: float = _key(DEM, Material.density, "kg/m3", POSITIVE, "particle density")
    kn: float = _key(DEM, Material.kn, "N/m", POSITIVE, "normal contact stiffness (linear spring)")
    kt: float = _key(DEM, Material.kt, "N/m", POSITIVE, "tangential contact stiffness")
    restitution: float = _key(DEM, Material.restitution, "-", up_to_one(), "coefficient of restitution")
    friction: float = _key(DEM, Material.friction, "-", at_least_zero(), "sliding friction coefficient")
    rolling_friction: float = _key(DEM, Material.rolling_friction, "-", at_least_zero("none"),
                                   "rolling friction mu_r of LIGGGHTS's cdt model; 0: none (the study's contact)")
    n_particles: int = _key(DEM, 8230, "-", WHOLE_POSITIVE,
                            "particles at t = 0 (a periodic riser: from solid_fraction)")
    solid_fraction: float = _key(DEM, -1.0, "-", negative_for("case 1's"),
                                 "a periodic riser's inventory as its mean slab solid fraction N pi d_p^2 / (4 D L); "
                                 "< 0: case 1's (n_particles in the default riser)")
    packing_height: float = _key(DEM, -1.0, "m", negative_for("the riser's top"),
                                 "top of the initial random packing; < 0: the riser's top")
    packing_bottom: float = _key(DEM, 0.0, "m", at_least_zero(), "bottom of the initial random packing")
    packing: str = _key(DEM, "random", "-", one_of(("random", "lattice")),
                        "the initial packing: random (random sequential addition, no overlap) or lattice (a "
                        "rectangular lattice, filled row by row: a homogeneous suspension)")
    seed: int = _key(DEM, 1, "-", WHOLE_POSITIVE, "random seed of the initial packing and of the feed")
    # models
    hamaker: float = _key(DEM, 1.0e-20, "J", at_least_zero("no van der Waals"),
                          "Hamaker constant of the van der Waals force; 0 switches it off")
    vdw_h0: float = _key(DEM, kernels.H0, "m", POSITIVE,
                         "minimum separation H0 of the van der Waals force: it is capped at its value at H0 (pairs in"
                         " contact included)")
    vdw_cutgap: float = _key(DEM, -1.0, "m", negative_for("d_p / 2"),
                             "gap beyond which van der Waals is cut off; < 0: d_p / 2")
    # the drag choice (physics.md 3.2a): law x porosity x correction
    drag_law: str = _key(DEM, "study", "-", one_of(drag.LAWS),
                         f"drag law: {', '.join(drag.LAWS)} (liggfoam keys: what each is)")
    drag_porosity: str = _key(DEM, "pcdd", "-", one_of(drag.POROSITIES),
                              "the porosity the drag law is evaluated at: pcdd (the particle's own eps_i), cell (its "
                              "cell's eps_3D)")
    drag_correction: str = _key(DEM, "none", "-", one_of(drag.CORRECTIONS),
                                "factor H on the drag: none, constant (drag_correction_factor), emms (Yang et al. "
                                "2003), filtered (Igci et al. 2012; drag_filter_size)")
    drag_correction_factor: float = _key(DEM, 1.0, "-", POSITIVE, "H of the constant drag correction")
    drag_filter_size: float = _key(DEM, -1.0, "m", negative_for("the cell's"),
                                   "filter size of the filtered drag correction; < 0: the cell's (dx dy d_p)^(1/3)")
    drag_model: str = _key(DEM, "", "-", one_of(("", *drag.ALIASES)),
                           f"an older name of a whole drag choice ({', '.join(drag.ALIASES)}): sets "
                           "drag_law and drag_porosity, no correction; empty: those keys")
    smoothing_factor: float = _key(DEM, 2.5, "-", POSITIVE, "PCDD smoothing length h = factor x d_p")
    pcdd_lambda: float = _key(DEM, -1.0, "-", nonzero_for("calibrated on the initial packing"),
                              "lambda of the PCDD porosity; < 0: calibrated on the initial packing (a bed that does "
                              "not fill the riser: give the riser's value)")
    mirror: str = _key(DEM, "walls", "-", one_of(kernels.MIRRORS),
                       "virtual particles of the PCDD sums: mirror images across the side walls, walls+bottom, or "
                       "none")
    inlet_vdw: bool = _key(DEM, False, "-", SWITCH, "van der Waals attraction from the inlet plane y = 0 too")
    coupling_weights: str = _key(GAS, "cell", "-",
                                 one_of(gas_options.COUPLING_WEIGHTS, gas_options.RETIRED_COUPLING_WEIGHTS),
                                 "particle-gas momentum exchange: cell (its own cell both ways) or bilinear (four "
                                 "cell centres, the same weights both ways)")
    volume_ramp_steps: int = _key(GAS, 50, "-", whole_or_zero("at once"),
                                  "CFD steps over which a fed or removed particle's volume comes or goes")
    drag_coupling: str = _key(GAS, "semi-implicit", "-", one_of(gas_options.DRAG_COUPLINGS),
                              "how the gas takes the drag: semi-implicit (-Fp - K (U - U^n), K linearised per cell: "
                              "stable in dense cells) or explicit (unstable once dt K / (rho_g eps) > 1)")
    continuity_volume: str = _key(GAS, "conserving", "-", one_of(gas_options.CONTINUITY_VOLUMES),
                                  "d(eps)/dt of the continuity equation: conserving (the gas volume changes only by "
                                  "solid coming in or going out) or mapped (moving particles pulse the pressure)")
    pressure_solver: str = _key(GAS, "auto", "-", one_of(gas_options.PRESSURE_SOLVERS),
                                "pressure corrections: direct (to round-off, one CFD rank), PCG (to the gas "
                                "tolerance), auto (direct on one rank, PCG on more)")
    pseudo_2d: str = _key(GAS, "study", "-", one_of(gas_options.PSEUDO_2D_READINGS),
                          "the gas's share of the slab particles' drag: study (all of it, the study's reading) or "
                          "consistent (each cell's times (1 - eps_3D) / ((2/3)(1 - eps_2D)): gas and solids see the "
                          "same 3D bed)")
    momentum_coupling: str = _key(GAS, "two-way", "-", one_of(gas_options.MOMENTUM_COUPLINGS),
                                  "two-way, or one-way (the gas feels no drag: verification)")
    eps_min: float = _key(DEM_AND_GAS, 0.45, "-", FRACTION, "lower bound of the 3D porosity")
    # gas
    inlet_velocity: float = _key(GAS, 1.7, "m/s", FINITE, "superficial gas velocity u0 at the inlet")
    inlet_ramp_start: float = _key(GAS, 0.0, "s", at_least_zero("from the start"),
                                   "the inlet velocity is 0 until this time ...")
    inlet_ramp_time: float = _key(GAS, 0.0, "s", at_least_zero("at once"),
                                  "... then rises linearly to inlet_velocity over this time (0: at once)")
    rho_gas: float = _key(DEM_AND_GAS, 1.28, "kg/m3", POSITIVE, "gas density")
    mu_gas: float = _key(DEM_AND_GAS, 1.7e-5, "Pa s", POSITIVE, "gas viscosity")
    gravity: float = _key(DEM_AND_GAS, 9.81, "m/s2", FINITE, "gravitational acceleration (downwards)")
    # time
    dem_dt: float = _key(DEM_AND_GAS, 2.5e-7, "s", POSITIVE, "DEM time step")
    cfd_dt: float = _key(DEM_AND_GAS, 2.0e-6, "s", POSITIVE,
                         "CFD time step (a whole number of DEM steps: the exchange interval)")
    end_time: float = _key(DEM_AND_GAS, 0.625, "s", POSITIVE, "simulated time of the run")
    # outlet and feed
    feed_mode: str = _key(DEM, "refill", "-", one_of(("refill", "rate", "closed")),
                          "refill (every particle leaving is fed back), rate (also feed_rate more per CFD step up to "
                          "feed_target), closed (a top wall)")
    feed_rate: int = _key(DEM, 1, "-", WHOLE_POSITIVE, "particles fed per CFD step (rate mode)")
    feed_target: int = _key(DEM, 9600, "-", WHOLE_POSITIVE, "particles to reach (rate mode)")
    feed_zone_height: float = _key(DEM, -1.0, "m", negative_for("the whole riser"),
                                   "fed particles take the lowest free places below it; < 0: the whole riser")
    feed_velocity: float = _key(DEM, 0.0, "m/s", FINITE, "vertical velocity of fed particles (the study: at rest)")
    flux_window: float = _key(DEM, 0.01, "s", POSITIVE, "window of the outlet solids flux G_s")
    # A particle above the outlet may wait for LIGGGHTS's next re-neighbouring
    # (one every few tens of steps in a riser) instead of forcing one, which
    # costs every neighbour list a build: 12.5 us against tens of ms.
    outlet_wait: int = _key(DEM, 50, "-", whole_or_zero("removed at the next step"),
                            "DEM steps a particle above the outlet may wait to be removed; 0: at the next step")
    # output and running
    thermo_every: int = _key(DEM, 800, "-", WHOLE_POSITIVE, "DEM steps between progress lines (LIGGGHTS thermo)")
    dump_every: int = _key(DEM, 8000, "-", whole_or_zero("none"), "DEM steps between particle snapshots; 0: none")
    cfd_write_every: int = _key(GAS, 1000, "-", WHOLE_POSITIVE,
                                "CFD steps between gas-field writes (and their VTK files)")
    gas_log_every: int = _key(GAS, 0, "-", whole_or_zero("at each gas-field write"),
                              "CFD steps between the gas solver's whole log blocks (residuals, Courant number, "
                              "volume balance, momentum exchanged); every step's row goes to "
                              "cfd/postProcessing/gasSteps.csv")
    dump_format: str = _key(LAUNCHER, "hdf5", "-", one_of(("hdf5", "text")),
                            "where particle snapshots and gas writes go: hdf5 (one file, series.h5 with series.xdmf "
                            "for ParaView, the text snapshots deleted once in it) or text (LIGGGHTS's text snapshots "
                            "and a VTK file per snapshot and gas write)")
    probe_height: float = _key(GAS, 0.015125, "m", FINITE, "height H of the row of porosity probes")
    probe_every: int = _key(GAS, 10, "-", whole_or_zero("none"), "CFD steps between probe rows; 0: none")
    wall_forces: bool = _key(DEM, False, "-", SWITCH,
                             "the walls' vertical force on the particles in the progress columns (liggfoam verify "
                             "riser-momentum)")
    checkpoint_every: float = _key(DEM_AND_GAS, 0.0, "s", at_least_zero("none"),
                                   "simulated time between checkpoints; 0: none")
    dem_ranks: int = _key(DEM, 1, "-", WHOLE_POSITIVE, "MPI ranks of LIGGGHTS")
    cfd_ranks: int = _key(GAS, 1, "-", WHOLE_POSITIVE, "MPI ranks of pcddFoam")
    mpi_launcher: str = _key(LAUNCHER, "mpirun", "-", one_of(LAUNCHERS),
                             "what starts each code on its ranks: mpirun (Open MPI's, without core binding), mpiexec "
                             "(the MPI standard's), srun (Slurm's, inside a batch job: a run's ranks may span nodes)")
    timeout: float = _key(DEM, 120.0, "s", POSITIVE, "longest wait of either code for the other")
    coupling_schedule: str = _key(DEM, "lockstep", "-", one_of(protocol.SCHEDULES),
                                  "lockstep (the DEM waits for the gas of each CFD step) or overlapped (both codes at"
                                  " once, the gas one CFD step behind)")
    # numerical guards: the run stops when one is exceeded, naming the step,
    # the cell or particle and the value
    max_courant: float = _key(GAS, 1.0, "-", POSITIVE, "largest gas Courant number u dt / dx of any cell")
    max_particle_cfl: float = _key(GAS, 0.2, "-", POSITIVE, "largest |v| dem_dt / d_p of any particle at an exchange")
    max_overlap: float = _key(DEM, 0.5, "-", POSITIVE, "largest contact overlap / mean diameter of any pair")
    # what the statistics of liggfoam post mean (the study's); they change
    # nothing of a run: liggfoam post --set gives others to a finished one
    average_from: float = _key(POST, 0.2, "s", at_least_zero(),
                               "statistics over t > this (a run ending before it + 0.05 s: its second half)")
    backmixing_height: float = _key(POST, 0.01, "m", at_least_zero(),
                                    "backmixing: the particles below this height (above the riser: the whole riser)")
    dense_eps: float = _key(POST, 0.85, "-", FRACTION, "a cluster: connected cells of 3D porosity below this")
    slug_extent: float = _key(POST, 2.0 / 3.0, "-", FRACTION, "a slug: a cluster wider than this share of the riser")
    budget_dense_eps: float = _key(POST, 0.8, "-", FRACTION,
                                   "the solids' force budget: a particle where the gas porosity is below this is in a"
                                   " dense plug ...")
    budget_dilute_eps: float = _key(POST, 0.95, "-", FRACTION,
                                    "... at or above this in the dilute phase (between: intermediate)")

    def __post_init__(self):
        # A periodic riser's inventory follows from its solid fraction
        # (case_checks refuses an n_particles given beside it).
        if self.riser == "periodic" and self.n_particles == _DEFAULTS["n_particles"]:
            object.__setattr__(self, "n_particles", self.periodic_inventory())
        # An older name becomes the parts it stands for, unless they are set
        # otherwise (then case_checks names the conflict).
        if self.drag_model in drag.ALIASES:
            wanted = self.drag_alias_parts()
            if not self.drag_alias_conflicts():
                for key, value in wanted.items():
                    object.__setattr__(self, key, value)
                object.__setattr__(self, "drag_model", "")

    def slab_solids_density(self) -> float:
        """The particles' mass per slab volume D L d_p [kg/m3] at the initial
        count (a periodic riser's holds): times their mean v_y, the solids'
        mean flux on the slab basis."""
        return self.n_particles * self.material.mass / (self.width * self.height * self.diameter)

    def periodic_solid_fraction(self) -> float:
        """The periodic riser's mean slab solid fraction: solid_fraction, or
        case 1's (the default inventory in the default riser)."""
        if self.solid_fraction > 0:
            return self.solid_fraction
        return (_DEFAULTS["n_particles"] * math.pi * _DEFAULTS["diameter"] ** 2 / 4
                / (_DEFAULTS["width"] * _DEFAULTS["height"]))

    def periodic_inventory(self) -> int:
        """The particles of a periodic riser at its solid fraction (nearest
        whole number; case 1's fraction in a 10 mm period: 2058)."""
        try:
            count = self.periodic_solid_fraction() * self.width * self.height / (math.pi * self.diameter ** 2 / 4)
        except (TypeError, ZeroDivisionError):
            return self.n_particles  # case_checks names the bad value
        # 1e-9: a half that rounding put just below (8230 / 4 = 2057.5)
        return int(math.floor(count + 0.5 + 1e-9)) if math.isfinite(count) else self.n_particles

    def drag_alias_parts(self) -> dict:
        law, porosity = drag.ALIASES[self.drag_model]
        return {"drag_law": law, "drag_porosity": porosity, "drag_correction": "none"}

    def drag_alias_conflicts(self) -> list[str]:
        """The parts of the choice set otherwise than the older name drag_model says."""
        default = {f.name: f.default for f in fields(RunCase)}
        return [f"{key} = {getattr(self, key)!r}" for key, value in self.drag_alias_parts().items()
                if getattr(self, key) not in (value, default[key])]

    # --- derived ---
    @property
    def drag_choice(self) -> drag.DragChoice:
        """The drag choice with its correction's parameters (call after validate)."""
        cells = (self.width / self.nx * self.height / self.ny * self.diameter) ** (1.0 / 3.0)
        values = {"factor": self.drag_correction_factor,
                  "filter_size": self.drag_filter_size if self.drag_filter_size > 0 else cells,
                  "terminal_velocity": drag.stokes_terminal_velocity(self.diameter, self.density, self.rho_gas,
                                                                     self.mu_gas, self.gravity),
                  "gravity": self.gravity}
        parameters = tuple((p.name, float(values[p.name])) for p in drag.CORRECTIONS[self.drag_correction].parameters)
        return drag.DragChoice(self.drag_law, self.drag_porosity, self.drag_correction, parameters)

    @property
    def vdw_cut_off_gap(self) -> float:
        """The surface gap beyond which van der Waals is cut off [m]:
        vdw_cutgap, or d_p / 2 when that is negative."""
        return self.vdw_cutgap if self.vdw_cutgap > 0 else self.diameter / 2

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
        """The particles' centres at t = 0: random, non-overlapping, reproducible
        by the seed, or on a lattice (``packing``)."""
        fill = self.packing_height if self.packing_height > 0 else self.height
        if self.packing == "lattice":
            x, y = kernels.lattice_packing(self.n_particles, self.width, fill - self.packing_bottom, self.diameter)
        else:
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
    def liggghts_input(self, address: str) -> str:
        """The LIGGGHTS input of a run from the initial packing (dem_input.py)."""
        return dem_input.new_run(self, address)

    def resumed_liggghts_input(self, address: str, restart_file: str) -> str:
        """The LIGGGHTS input that continues a run from a restart file (dem_input.py)."""
        return dem_input.resumed_run(self, address, restart_file)


#: Every key's default (RunCase's own).
_DEFAULTS = {f.name: f.default for f in fields(RunCase)}
#: The rule of every key's values (key_rules).
ALLOWED = {f.name: f.metadata["allowed"] for f in fields(RunCase)}
#: The words of every key that takes a choice.
WORD_CHOICES = {name: rule.choices for name, rule in ALLOWED.items() if rule.choices is not None}
#: The keys that define post-processing statistics, not the run.
STATISTICS_KEYS = tuple(f.name for f in fields(RunCase) if f.metadata["goes_to"] == POST)
#: Keys that change how much a run logs, not what it computes or writes
#: besides its logs: a complete run made with another value is still a run
#: of these inputs.
LOG_ONLY_KEYS = ("gas_log_every",)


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
