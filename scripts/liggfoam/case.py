"""A run's inputs (SPEC.md 1-3): one typed parameter set, read from a case's
``case.toml``, validated in one place (every problem reported at once), and
turned into the LIGGGHTS input and the OpenFOAM case of a coupled run."""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

from . import contact, kernels, protocol
from .foam_case import CaseError, GasCase, coupling_option_problems
from .liggghts_input import Material, create_particles, header, pseudo_2d, walls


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

    def problems(self) -> list[str]:
        out = []
        positive = ("width", "height", "diameter", "density", "kn", "kt", "rho_gas", "mu_gas",
                    "dem_dt", "cfd_dt", "end_time", "smoothing_factor", "flux_window", "timeout",
                    "max_courant", "max_particle_cfl", "max_overlap")
        for name in positive:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                out.append(f"{name}: must be a positive number, got {v!r}")
        for name in ("nx", "ny", "n_particles", "seed", "thermo_every", "cfd_write_every", "dem_ranks",
                     "cfd_ranks", "feed_rate", "feed_target"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                out.append(f"{name}: must be a whole number >= 1, got {v!r}")
        for name in ("dump_every", "probe_every"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 0):
                out.append(f"{name}: must be a whole number >= 0 (0: none), got {v!r}")
        if not (isinstance(self.outlet_wait, int) and not isinstance(self.outlet_wait, bool)
                and self.outlet_wait >= 0):
            out.append(f"outlet_wait: must be a whole number of DEM steps >= 0 (0: removed at the next step), "
                       f"got {self.outlet_wait!r}")
        if not (isinstance(self.checkpoint_every, (int, float)) and math.isfinite(self.checkpoint_every)
                and self.checkpoint_every >= 0):
            out.append(f"checkpoint_every: must be a number of seconds >= 0 (0: none), got {self.checkpoint_every!r}")
        for name in ("inlet_velocity", "gravity", "hamaker", "feed_velocity"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                out.append(f"{name}: must be a finite number, got {v!r}")
        def number(v):
            return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if number(self.hamaker) and self.hamaker < 0:
            out.append(f"hamaker: must be >= 0 (0 switches vdW off), got {self.hamaker}")
        if not (number(self.restitution) and 0 < self.restitution <= 1):
            out.append(f"restitution: must lie in (0, 1], got {self.restitution!r}")
        for name in ("friction", "rolling_friction"):
            if not (number(getattr(self, name)) and getattr(self, name) >= 0):
                out.append(f"{name}: must be a number >= 0, got {getattr(self, name)!r}")
        if not (number(self.eps_min) and 0 < self.eps_min < 1):
            out.append(f"eps_min: must lie in (0, 1), got {self.eps_min!r}")
        for name in ("packing_height", "vdw_cutgap", "feed_zone_height", "probe_height", "pcdd_lambda"):
            if not number(getattr(self, name)):
                out.append(f"{name}: must be a number (negative: the default), got {getattr(self, name)!r}")
        if self.drag_model not in kernels.DRAG_MODELS:
            out.append(f"drag_model: must be one of {', '.join(kernels.DRAG_MODELS)}, got {self.drag_model!r}")
        if self.feed_mode not in FEED_MODES:
            out.append(f"feed_mode: must be one of {', '.join(FEED_MODES)}, got {self.feed_mode!r}")
        if self.mirror not in MIRRORS:
            out.append(f"mirror: must be one of {', '.join(MIRRORS)}, got {self.mirror!r}")
        for name in ("inlet_vdw", "wall_forces"):
            if not isinstance(getattr(self, name), bool):
                out.append(f"{name}: must be true or false, got {getattr(self, name)!r}")
        out += coupling_option_problems(self, self.cfd_ranks)
        if self.coupling_schedule not in protocol.SCHEDULES:
            out.append(f"coupling_schedule: must be one of {', '.join(protocol.SCHEDULES)}, "
                       f"got {self.coupling_schedule!r}")
        if out:
            return out
        ratio = self.cfd_dt / self.dem_dt
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            out.append(f"cfd_dt: {self.cfd_dt} s is not a whole multiple of dem_dt {self.dem_dt} s")
        if abs(self.end_time / self.cfd_dt - round(self.end_time / self.cfd_dt)) > 1e-6:
            out.append(f"end_time: {self.end_time} s is not a whole number of CFD steps of {self.cfd_dt} s")
        if self.checkpoint_every and abs(self.checkpoint_every / self.cfd_dt
                                         - round(self.checkpoint_every / self.cfd_dt)) > 1e-6:
            out.append(f"checkpoint_every: {self.checkpoint_every} s is not a whole number of CFD steps of "
                       f"{self.cfd_dt} s")
        for name in ("thermo_every", "dump_every"):
            if getattr(self, name) % self.interval:
                out.append(f"{name}: {getattr(self, name)} DEM steps is not a multiple of the exchange "
                           f"interval ({self.interval} DEM steps)")
        # Contact time against the DEM step (at least 10 steps per contact).
        t_c = contact.contact_time(self.kn, self.material.mass / 2)  # undamped: the shortest
        if t_c < 10 * self.dem_dt:
            out.append(f"dem_dt: {self.dem_dt} s gives {t_c / self.dem_dt:.1f} steps per contact "
                       f"(contact time {t_c:.3g} s); at least 10 are needed")
        fill = self.packing_height if self.packing_height > 0 else self.height
        bottom = self.packing_bottom if number(self.packing_bottom) and 0 <= self.packing_bottom < fill else 0.0
        solid = self.n_particles * math.pi * self.diameter**2 / 4 / (self.width * (fill - bottom))
        if solid > 0.5:
            out.append(f"n_particles: {self.n_particles} discs cover {solid:.0%} of the packing region; "
                       "random packing cannot place more than about 50 %")
        if self.packing_height > self.height:
            out.append(f"packing_height: {self.packing_height} m is above the riser height {self.height} m")
        if number(self.pcdd_lambda) and self.pcdd_lambda == 0:
            out.append("pcdd_lambda: must be > 0 (a given lambda) or < 0 (calibrated), got 0")
        if not (number(self.packing_bottom) and 0 <= self.packing_bottom < fill - self.diameter):
            out.append(f"packing_bottom: must be a number >= 0 at least a diameter below the packing's top "
                       f"({fill} m), got {self.packing_bottom!r}")
        half_cell = self.height / self.ny / 2
        if self.probe_every and not half_cell <= self.probe_height <= self.height - half_cell:
            out.append(f"probe_height: {self.probe_height} m is not inside the riser (0, {self.height}) "
                       "by half a cell")
        if self.feed_zone_height > 0 and self.feed_zone_height < self.diameter:
            out.append(f"feed_zone_height: {self.feed_zone_height} m is lower than a particle")
        if self.cfd_ranks > self.ny:
            out.append(f"cfd_ranks: {self.cfd_ranks} ranks cannot share {self.ny} cell rows")
        if self.feed_mode == "rate" and self.feed_target < self.n_particles:
            out.append(f"feed_target: {self.feed_target} is below the initial {self.n_particles} particles")
        return out

    def validate(self) -> None:
        issues = self.problems()
        if issues:
            raise CaseError(f"invalid case {self.name!r}:\n  " + "\n  ".join(issues))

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

    def initial_packing(self):
        fill = self.packing_height if self.packing_height > 0 else self.height
        x, y = kernels.random_packing(self.n_particles, self.width, fill - self.packing_bottom, self.diameter,
                                      self.seed)
        return x, y + self.packing_bottom

    def liggghts_input(self, address: str) -> str:
        mat = self.material
        h = self.smoothing_factor * self.diameter
        cut = self.vdw_cutgap if self.vdw_cutgap > 0 else self.diameter / 2
        zone = self.feed_zone_height if self.feed_zone_height > 0 else self.height
        x, y = self.initial_packing()
        if self.hamaker > 0:
            pair = (f"pair_style      hybrid/overlay gran {mat.contact_model} "
                    f"vdw/hamaker {self.hamaker!r} cutgap {cut!r}\n"
                    "pair_coeff      * * gran\npair_coeff      * * vdw/hamaker\n")
            faces = "xlo xhi ylo" if self.inlet_vdw else "xlo xhi"
            wall_vdw = f"fix             wallvdw all wall/vdw {self.hamaker!r} cutgap {cut!r} walls {faces}\n"
        else:
            pair = f"pair_style      gran {mat.contact_model}\npair_coeff      * *\n"
            wall_vdw = ""
        # walls 0, 1, 2: x = 0, x = D, y = 0 (liggghts_input.walls)
        wall_force_means = (
            "compute         wallfsum all reduce sum f_force_wall0[2] f_force_wall1[2] f_force_wall2[2]\n"
            f"fix             wallf all ave/time 1 {self.thermo_every} {self.thermo_every} "
            "c_wallfsum[1] c_wallfsum[2] c_wallfsum[3]\n" if self.wall_forces else "")
        # (an id short enough for LIGGGHTS's eight-character column headers)
        wall_force_columns = " f_wallf[1] f_wallf[2] f_wallf[3]" if self.wall_forces else ""
        feed = (f"mode rate {self.feed_rate} {self.interval} {self.feed_target}"
                if self.feed_mode == "rate" else "mode refill")
        # closed: the top is a wall below the removal plane, so nothing leaves
        outlet = f" outlet {2 * self.height!r}" if self.feed_mode == "closed" else ""
        # No 'dump_modify sort id': LIGGGHTS 3.8 sizes its sort buffer by the
        # ids of the first dump and writes past it once fed particles get
        # larger ids (seen under valgrind). Readers sort by id themselves.
        # One file per snapshot (dump/particles_STEP.txt), so that each is
        # complete once the next one appears: the launcher turns them into
        # VTK while the run goes. f_drag[1] is eps_i, [2..3] the drag.
        dump = (f"dump            particles all custom {self.dump_every} dump/particles_*.txt "
                "id x y vx vy radius f_drag[1] f_drag[2] f_drag[3]\n"
                'dump_modify     particles format "%d %.10g %.10g %.10g %.10g %.6g %.8g %.6g %.6g"\n'
                if self.dump_every else "")
        return (f"# liggfoam run of case {self.name}: generated, do not edit (edit case.toml)\n"
                + header(self.width, self.height, mat, ghost_reach=3 * h if self.dem_ranks > 1 else None,
                         pair_reach=self.diameter + (cut if self.hamaker > 0 else 0.0))
                + pair + walls(self.width, self.height, mat, top=self.feed_mode == "closed",
                               store_force=self.wall_forces) + wall_vdw
                + f"timestep        {self.dem_dt!r}\n"
                + create_particles(x, y, mat)
                + f"fix             drag all pcdd/drag model {self.drag_model} rho_g {self.rho_gas!r} "
                  f"mu_g {self.mu_gas!r} h {h!r} eps_min {self.eps_min!r} every {self.interval} "
                  f"mirror {self.mirror} max_overlap {self.max_overlap!r}"
                  + (f" lambda {self.pcdd_lambda!r}" if self.pcdd_lambda > 0 else "") + "\n"
                + f"fix             gravity all gravity {self.gravity!r} vector 0.0 -1.0 0.0\n"
                + f"fix             feed all riser/feed{outlet} zone 0.0 {zone!r} {feed} seed {self.seed} "
                  f"velocity 0.0 {float(self.feed_velocity)!r} "
                  f"window {self.flux_window!r} wait {self.outlet_wait} flux outlet_flux.csv "
                  "removals outlet_removed.csv\n"
                + f"fix             couple all couple/socket {address} drag drag grid {self.nx} {self.ny} "
                  f"interval {self.interval} timeout {self.timeout!r} capacity {max(self.n_particles, self.feed_target) * 2} "
                  f"schedule {self.coupling_schedule} stop ../{STOP_FILE} {CHECKPOINT_RESTARTS}\n"
                + "fix             integrate all nve/sphere\n" + pseudo_2d()
                + "variable        vym equal vcm(all,y)\n"
                + wall_force_means
                + "thermo_style    custom step time atoms f_feed[1] f_feed[2] f_feed[4] f_feed[5] v_vym f_drag "
                  f"f_drag[4] f_couple[1] f_couple[2] f_couple[3]{wall_force_columns} cpu\n"
                # flush: the progress line and 'liggfoam post' read the log while the run goes
                + f"thermo_modify   format float %.10g flush yes\nthermo          {self.thermo_every}\n"
                + dump
                + self._runs(0))

    def checkpoint_steps(self) -> list[int]:
        """DEM steps of the periodic checkpoints (the run's end included)."""
        every = self.checkpoint_exchanges * self.interval
        return list(range(every, self.dem_steps, every)) + [self.dem_steps] if every else []

    def _runs(self, start: int) -> str:
        """The run commands from DEM step `start` on. With checkpoints, one
        run per checkpoint interval and a write_restart after each: between
        runs LIGGGHTS packs the contact histories up to date (a restart file
        written inside a run holds those of the step before), and the
        continued run's set-up is then the one the uninterrupted run does.
        A restart file of step S is written before the exchange of S; it goes
        with pcddFoam's time folder of the same time."""
        ends = [s for s in self.checkpoint_steps() if s > start] or [self.dem_steps]
        lines = [f"run             {end}{' upto' if start or n else ''}\n"
                 + (f"write_restart   {CHECKPOINT_RESTARTS.replace('*', str(end))}\n"
                    if self.checkpoint_exchanges else "") for n, end in enumerate(ends)]
        return "".join(lines)


    def resumed_liggghts_input(self, address: str, restart_file: str) -> str:
        """The LIGGGHTS input that continues a run from a restart file: the
        restart holds the box, the particles, the pair style and the fixes'
        saved states; every setting it does not hold is given again, as in
        the original input, and fix riser/feed appends to its files."""
        lines = self.liggghts_input(address).splitlines()
        before = [line for line in lines if line.startswith(("atom_style", "atom_modify", "newton", "units"))]
        after = [line + " append yes" if " riser/feed " in line else line for line in lines
                 if line.startswith(_NOT_IN_RESTART_FILES)]
        step = int(re.search(r"dem\.(\d+)\.restart$", restart_file).group(1))
        return (f"# liggfoam run of case {self.name} continued from {restart_file}: generated, do not edit\n"
                "log             log.liggghts append\n" + "\n".join(before)
                + f"\nread_restart    {restart_file}\n" + "\n".join(after) + "\n" + self._runs(step))


# Settings a LIGGGHTS restart file does not keep (or not all of: pair gran
# loses some of its model settings, measured): given again when a run
# continues. The contact histories survive a pair_style given again.
_NOT_IN_RESTART_FILES = ("communicate", "neighbor", "neigh_modify", "pair_style", "pair_coeff", "fix ", "compute ",
                         "timestep",
                         "variable", "thermo", "dump")
CHECKPOINT_RESTARTS = "checkpoints/dem.*.restart"  # relative to RUN_DIR/dem
FEED_MODES = ("refill", "rate", "closed")
MIRRORS = ("walls", "walls+bottom", "none")
STOP_FILE = "STOP"  # in RUN_DIR: fix couple/socket stops at its next exchange with a checkpoint


def load_case(path: Path, overrides: dict | None = None) -> RunCase:
    """A RunCase from CASE_DIR/case.toml (or a .toml file), rejecting unknown keys."""
    path = Path(path)
    toml = path / "case.toml" if path.is_dir() else path
    if not toml.is_file():
        raise CaseError(f"{toml}: no such case file")
    with open(toml, "rb") as f:
        values = tomllib.load(f)
    values.update(overrides or {})
    known = {f.name: f for f in fields(RunCase)}
    unknown = sorted(set(values) - set(known))
    problems = [f"{k}: unknown key (known: {', '.join(sorted(known))})" for k in unknown]
    for key, value in values.items():
        if key in known and known[key].type in ("float",) and isinstance(value, int):
            values[key] = float(value)
    if problems:
        raise CaseError(f"invalid case file {toml}:\n  " + "\n  ".join(problems))
    values.setdefault("name", toml.parent.name)
    case = RunCase(**values)
    case.validate()
    return case

