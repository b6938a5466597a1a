"""OpenFOAM case generation: the gas side of a run, rendered from the one template.

The template in ``cases/template/openfoam`` reads every number from
``system/caseParameters``; this module writes that dictionary from a typed,
validated :class:`GasCase` and copies the template beside it. Defaults are
the riser and gas of physics.md 1.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from dataclasses import dataclass, fields
from pathlib import Path

from ..base import paths
from ..base.errors import CaseError
from ..models import kernels


#: How a particle exchanges momentum with the gas cells (pcddFoam's
#: couplingWeights family; the reference kernels' names).
COUPLING_WEIGHTS = kernels.COUPLING_WEIGHTS
#: Words a key took once and takes no more: a run made with one is refused
#: (it cannot be resumed or branched) with why it went.
RETIRED_WORDS = {"coupling_weights": {
    "wallNodes": "the older scheme (the gas towards zero at the walls, the reaction whole into the cell) made "
                 "the wall cells' gas run ahead of the core; it was retired: a run made with it cannot be resumed "
                 "or branched (give cell or bilinear to a new run)"}}
#: How the gas takes the particles' drag (pcddFoam's dragCoupling): the case
#: key's values and the solver's words.
DRAG_COUPLINGS = {"semi-implicit": "semiImplicit", "explicit": "explicit"}
#: Whether the gas takes the particles' drag back (pcddFoam's
#: momentumCoupling): the case key's values and the solver's words.
MOMENTUM_COUPLINGS = {"two-way": "twoWay", "one-way": "oneWay"}
#: The continuity equation's d(eps)/dt (pcddFoam's continuityVolume).
CONTINUITY_VOLUMES = ("conserving", "mapped")
#: How much of the slab's drag the gas takes (pcddFoam's pseudo2D,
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


#: The gas side's keys that take one of a set of words, and the words.
GAS_WORD_CHOICES = {"coupling_weights": COUPLING_WEIGHTS, "drag_coupling": tuple(DRAG_COUPLINGS),
                    "momentum_coupling": tuple(MOMENTUM_COUPLINGS), "pseudo_2d": PSEUDO_2D_READINGS,
                    "continuity_volume": CONTINUITY_VOLUMES, "pressure_solver": PRESSURE_SOLVERS, "riser": RISERS}


def word_problems(inputs, choices: dict[str, tuple[str, ...]]) -> list[str]:
    """A line for each key of ``choices`` whose value is none of its words
    (a retired word: why it went)."""
    out = []
    for key, words in choices.items():
        value = getattr(inputs, key)
        if value in RETIRED_WORDS.get(key, {}):
            out.append(f"{key}: {value}: {RETIRED_WORDS[key][value]}")
        elif value not in words:
            out.append(f"{key}: must be one of {', '.join(words)}, got {value!r}")
    return out


def coupling_option_problems(inputs, ranks) -> list[str]:
    """Problems of the gas side's coupling and solver options, named by their
    case keys (shared by a coupled run's inputs and the gas case alone);
    ``ranks``: the CFD rank count."""
    out = word_problems(inputs, GAS_WORD_CHOICES)
    for name, zero in (("inlet_ramp_start", "from the start"), ("inlet_ramp_time", "at once")):
        value = getattr(inputs, name)
        if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
                and value >= 0):
            out.append(f"{name}: must be a number of seconds >= 0 (0: {zero}), got {value!r}")
    if inputs.pressure_solver == "direct" and isinstance(ranks, int) and ranks > 1:
        out.append(f"pressure_solver: direct solves one rank's matrix; with {ranks} CFD ranks use PCG or auto")
    elif inputs.pressure_solver == "direct" and inputs.riser == "periodic":
        out.append("pressure_solver: direct solves a banded matrix; a periodic riser's couples its ends: "
                   "use PCG or auto")
    steps = inputs.volume_ramp_steps
    if not (isinstance(steps, int) and not isinstance(steps, bool) and steps >= 0):
        out.append(f"volume_ramp_steps: must be a whole number >= 0 (0: at once), got {steps!r}")
    return out


@dataclass(frozen=True)
class GasCase:
    """Gas-side inputs of a pseudo-2D riser run (physics.md 1 and 3.3), SI units."""

    width: float = 2.5e-3          # riser width D [m]
    height: float = 40e-3          # riser height L [m]
    thickness: float = 54e-6       # slab thickness = particle diameter [m]
    nx: int = 10                   # cells across
    ny: int = 160                  # cells up
    inlet_velocity: float = 1.7    # u0 [m/s]
    rho_gas: float = 1.28          # [kg/m3]
    mu_gas: float = 1.7e-5         # [Pa s]
    gravity: float = 9.81          # magnitude, acting in -y [m/s2]
    delta_t: float = 2.0e-6        # CFD step [s]
    end_time: float = 0.625        # [s]
    write_interval: int = 500      # CFD steps between writes
    p_tolerance: float = 1e-12     # absolute tolerance of the pressure solver
    n_correctors: int = 2          # PISO pressure corrections per step
    dem_delta_t: float = 2.5e-7    # DEM step [s]: delta_t must be a whole multiple
    eps_min: float = 0.45          # lower bound of the porosity
    particle_source: str = "none"  # none | file | series (standalone particles)
    particle_file: str = "constant/particles"
    particle_directory: str = "constant/particleSeries"
    ranks: int = 1                 # MPI ranks (decomposePar into slabs of cell rows)
    probe_height: float = 0.015125  # porosity probe row (physics.md 4 H) [m]
    probe_bins: int = 20           # bins across: centres at r = -0.95 ... 0.95
    probe_every: int = 0           # CFD steps between probe rows; 0: off
    max_courant: float = 1.0       # gas Courant number that stops the run
    max_particle_cfl: float = 0.2  # particle |v| dt_DEM / d_p that stops the run
    checkpoint_every: int = 0      # coupled: exchanges between checkpoint time folders; 0: none
    # cell: a particle's own cell gives its gas and takes its reaction;
    # bilinear: the four nearest cell centres, the same weights both ways
    coupling_weights: str = "cell"
    volume_ramp_steps: int = 50    # exchanges over which a fed or removed particle's volume comes or goes
    # semi-implicit: the gas feels -Fp - K (U - U^n), K the drag linearised
    # per cell, stable in dense cells; explicit: -Fp (unstable once
    # dt K / (rho_g eps) exceeds about 1)
    drag_coupling: str = "semi-implicit"
    # conserving: the gas volume changes only by the solid coming in or going
    # out; mapped: d(eps)/dt of the 3D porosity as it is (particles that only
    # move then push gas through the outlet: pressure pulses)
    continuity_volume: str = "conserving"
    # study: the gas takes the slab particles' whole drag; consistent: each
    # cell's times (1 - eps_3D) / ((2/3)(1 - eps_2D)), the 3D bed's share
    pseudo_2d: str = "study"
    # the pressure corrections: direct (banded LDL^T: to round-off, one
    # rank only), PCG (to p_tolerance), auto (direct on one rank, PCG on more)
    pressure_solver: str = "auto"
    # two-way: the gas takes the particles' drag back; one-way: it does not
    # (verification: a particle settling in gas that stays at rest)
    momentum_coupling: str = "two-way"
    # the inlet's superficial velocity: 0 until inlet_ramp_start, then rising
    # linearly to u0 over inlet_ramp_time (0: at once)
    inlet_ramp_start: float = 0.0  # s
    inlet_ramp_time: float = 0.0   # s
    # open: inlet at the bottom, outlet at the top; periodic: y periodic, the
    # gas driven by the mean pressure gradient that holds u0 (and its ramp)
    riser: str = "open"

    @property
    def pressure_solver_name(self) -> str:
        """The OpenFOAM solver of the pressure corrections."""
        direct = self.pressure_solver == "direct" or (self.pressure_solver == "auto" and self.ranks == 1
                                                      and self.riser != "periodic")
        return "bandedCholesky" if direct else "PCG"

    def problems(self) -> list[str]:
        """Every reason this case cannot run, as 'key: reason' lines."""
        out = []
        for name in ("width", "height", "thickness", "rho_gas", "mu_gas",
                     "delta_t", "end_time", "p_tolerance", "dem_delta_t", "eps_min", "max_courant",
                     "max_particle_cfl"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                out.append(f"{name}: must be a positive finite number, got {value!r}")
        for name in ("nx", "ny", "write_interval", "n_correctors", "ranks"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                out.append(f"{name}: must be a whole number >= 1, got {value!r}")
        for name in ("inlet_velocity", "gravity"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                out.append(f"{name}: must be a finite number, got {value!r}")
        if not (isinstance(self.probe_every, int) and self.probe_every >= 0):
            out.append(f"probe_every: must be a whole number >= 0 (0: off), got {self.probe_every!r}")
        if not (isinstance(self.probe_bins, int) and self.probe_bins >= 1):
            out.append(f"probe_bins: must be a whole number >= 1, got {self.probe_bins!r}")
        half = self.height / self.ny / 2 if isinstance(self.ny, int) and self.ny > 0 else 0
        if self.probe_every and isinstance(self.probe_height, (int, float)) and not (half <= self.probe_height <= self.height - half):
            out.append(f"probe_height: {self.probe_height} m must lie in the riser, one half cell from its ends")
        out += coupling_option_problems(self, self.ranks)
        if self.particle_source not in ("none", "file", "series"):
            out.append(f"particle_source: must be none, file or series, got {self.particle_source!r}")
        if not out:
            if self.delta_t > self.end_time:
                out.append(f"delta_t: {self.delta_t} is longer than end_time {self.end_time}")
            ratio = self.delta_t / self.dem_delta_t
            if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
                out.append(f"delta_t: {self.delta_t} s is not a whole multiple of dem_delta_t "
                           f"{self.dem_delta_t} s")
            if not 0 < self.eps_min < 1:
                out.append(f"eps_min: must lie in (0, 1), got {self.eps_min}")
        return out

    def validate(self) -> None:
        issues = self.problems()
        if issues:
            raise CaseError("invalid gas case:\n  " + "\n  ".join(issues))

    @property
    def steps(self) -> int:
        """Number of CFD steps to end_time."""
        return int(round(self.end_time / self.delta_t))

    def dictionary(self) -> str:
        """The body of ``system/caseParameters`` (OpenFOAM dictionary syntax)."""
        entries = {
            "width": self.width,
            "height": self.height,
            "thickness": self.thickness,
            "nx": self.nx,
            "ny": self.ny,
            "inletVelocity": self.inlet_velocity,
            "rhoGas": self.rho_gas,
            "muGas": self.mu_gas,
            "gravityY": -self.gravity,
            "deltaT": self.delta_t,
            "endTime": self.end_time,
            "writeInterval": self.write_interval,
            "pTolerance": self.p_tolerance,
            "nCorrectors": self.n_correctors,
            "demTimeStep": self.dem_delta_t,
            "epsMin": self.eps_min,
            "particleSource": self.particle_source,
            "particleFile": f'"{self.particle_file}"',
            "particleDirectory": f'"{self.particle_directory}"',
            "cfdRanks": self.ranks,
            "probeHeight": self.probe_height,
            "probeBins": self.probe_bins,
            "probeEvery": self.probe_every,
            "maxCourant": self.max_courant,
            "maxParticleCfl": self.max_particle_cfl,
            "checkpointEvery": self.checkpoint_every,
            "couplingWeights": self.coupling_weights,
            "volumeRampSteps": self.volume_ramp_steps,
            "dragCoupling": DRAG_COUPLINGS.get(self.drag_coupling, self.drag_coupling),
            "continuityVolume": self.continuity_volume,
            "pseudo2D": self.pseudo_2d,
            "momentumCoupling": MOMENTUM_COUPLINGS.get(self.momentum_coupling, self.momentum_coupling),
            "inletRampStart": float(self.inlet_ramp_start),
            "inletRampTime": float(self.inlet_ramp_time),
            "pSolver": self.pressure_solver_name,
            "riser": self.riser,
            "periodicY": "true" if self.riser == "periodic" else "false",
        }
        lines = [f"{key:<18}{value if isinstance(value, str) else repr(value)};"
                 for key, value in entries.items()]
        return "\n".join(lines) + "\n"


_HEADER = """\
/*--------------------------------*- C++ -*----------------------------------*\\
  Written by liggfoam from the case parameters: every number the case
  template uses. Regenerate the case rather than edit this file.
\\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    location    "system";
    object      caseParameters;
}

"""


def copy_template(template: Path, case_dir: Path, *, force: bool = False) -> Path:
    """Copy a case template into ``case_dir``; a non-empty folder is kept
    unless ``force``."""
    case_dir = Path(case_dir)
    if case_dir.exists() and any(case_dir.iterdir()):
        if not force:
            raise FileExistsError(f"{case_dir} is not empty and is kept (--force, or force=True, replaces it)")
        shutil.rmtree(case_dir)
    shutil.copytree(template, case_dir)
    return case_dir


def write_case(case_dir: Path, case: GasCase, *, force: bool = False) -> Path:
    """Render the OpenFOAM template into ``case_dir`` (refuses a non-empty folder
    unless ``force``) and return the folder."""
    case.validate()
    case_dir = copy_template(paths.TEMPLATE_OPENFOAM, case_dir, force=force)
    write_parameters(case_dir, case)
    (case_dir / "case.foam").touch()  # what ParaView's OpenFOAM reader opens
    return case_dir


def write_parameters(case_dir: Path, case: GasCase) -> Path:
    """The case's system/caseParameters (every input the gas side reads):
    also how a run extended or branched at a checkpoint gets its new ones."""
    path = Path(case_dir) / "system" / "caseParameters"
    path.write_text(_HEADER + case.dictionary())
    return path


def run_tool(case_dir: Path, command: list[str], log_name: str) -> Path:
    """Run an OpenFOAM program in ``case_dir`` with its output to ``log.<name>``;
    raise with the log's tail if it fails."""
    log = Path(case_dir) / f"log.{log_name}"
    with open(log, "w") as out:
        result = subprocess.run(command + ["-case", str(case_dir)], stdout=out,
                                stderr=subprocess.STDOUT, env=paths.openfoam_env())
    if result.returncode != 0:
        tail = "\n".join(log.read_text().splitlines()[-25:])
        raise RuntimeError(f"{command[0]} failed (exit {result.returncode}), see {log}:\n{tail}")
    return log


def mesh_case(case_dir: Path) -> Path:
    """blockMesh the riser mesh."""
    return run_tool(case_dir, ["blockMesh"], "blockMesh")


def decompose_case(case_dir: Path) -> Path:
    """decomposePar the meshed case for its ranks."""
    return run_tool(case_dir, ["decomposePar", "-force"], "decomposePar")


def run_gas_solver(case_dir: Path) -> Path:
    """Run pcddFoam on a meshed case; returns its log."""
    return run_tool(case_dir, [str(paths.executable("pcddFoam"))], "pcddFoam")


def case_from_mapping(values: dict) -> GasCase:
    """A GasCase from a mapping (e.g. a TOML table), rejecting unknown keys."""
    known = {f.name for f in fields(GasCase)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise CaseError("unknown gas case keys: " + ", ".join(unknown)
                        + "; known: " + ", ".join(sorted(known)))
    return GasCase(**values)
