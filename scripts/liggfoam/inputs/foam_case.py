"""OpenFOAM case generation: the gas side of a run, rendered from the one template.

The template in ``cases/template/openfoam`` reads every number from
``system/caseParameters``; this module writes that dictionary from a typed,
validated :class:`GasCase` and copies the template beside it. The gas case
is made from the key table (case.RunCase): a field for every key the table
sends to the gas, with its default, unit, rule and meaning, and the few the
gas case alone has. The dictionary names each by one rule (foam_name:
cfd_write_every is cfdWriteEvery), a choice's word by the same rule
(semi-implicit is semiImplicit); what the template needs in another form
is the short list DERIVED_ENTRIES.
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import field, fields, make_dataclass
from pathlib import Path

from ..base import paths
from ..base.errors import CaseError
from . import gas_options
from .case import RunCase
from .key_rules import POSITIVE, TEXT, WHOLE_POSITIVE, one_of, whole_or_zero

#: The coupled run's absolute tolerance of the PCG pressure solver on the
#: kinematic pressure [m2/s2] (the direct solver goes to round-off).
COUPLED_P_TOLERANCE = 1e-10
#: The table's gas keys that reach the gas case in another form (a
#: checkpoint's interval in exchanges, the solver counting them).
REPLACED_KEYS = ("checkpoint_every",)


def _own(default, allowed, unit: str, meaning: str):
    return field(default=default, metadata={"unit": unit, "allowed": allowed, "meaning": meaning})


#: The gas case's fields beyond the table's keys: a standalone case's
#: particles and solver settings a coupled run leaves at their defaults.
_OWN_FIELDS = [
    ("checkpoint_exchanges", "int", _own(0, whole_or_zero("none"), "-",
                                         "exchanges (CFD steps) between a coupled run's checkpoints")),
    ("p_tolerance", "float", _own(1e-12, POSITIVE, "m2/s2",
                                  "absolute tolerance of the PCG pressure solver (a coupled run's: "
                                  "COUPLED_P_TOLERANCE)")),
    ("n_correctors", "int", _own(2, WHOLE_POSITIVE, "-", "PISO pressure corrections per step")),
    ("particle_source", "str", _own("none", one_of(gas_options.PARTICLE_SOURCES), "-",
                                    "where the particles of a gas case alone come from: none, file, series")),
    ("particle_file", "str", _own("constant/particles", TEXT, "-", "the particle file of source file")),
    ("particle_directory", "str", _own("constant/particleSeries", TEXT, "-",
                                       "the folder of particle files named by time of source series")),
    ("probe_bins", "int", _own(20, WHOLE_POSITIVE, "-", "porosity probe bins across: centres at r = -0.95 ... 0.95")),
]

#: The table's keys the gas case holds, in the table's order.
TABLE_FIELDS = tuple(f.name for f in fields(RunCase) if "gas" in f.metadata["goes_to"]
                     and f.name not in REPLACED_KEYS)


class _GasCaseBehaviour:
    """What a gas case does (its fields: GasCase)."""

    @property
    def pressure_solver_name(self) -> str:
        """The OpenFOAM solver of the pressure corrections."""
        direct = gas_options.uses_direct_solver(self.pressure_solver, self.riser, self.cfd_ranks)
        return "bandedCholesky" if direct else "PCG"

    def problems(self) -> list[str]:
        """Every reason this case cannot run, as 'key: reason' lines."""
        out = []
        for f in fields(self):
            out += f.metadata["allowed"].problems(f.name, getattr(self, f.name))
        if out:
            return out
        out += gas_options.pressure_solver_problems(self.pressure_solver, self.riser, self.cfd_ranks)
        if self.cfd_dt > self.end_time:
            out.append(f"cfd_dt: {self.cfd_dt} is longer than end_time {self.end_time}")
        out += gas_options.step_problems(self.cfd_dt, self.dem_dt)
        return out + gas_options.probe_problems(self.probe_every, self.probe_height, self.height, self.ny)

    def validate(self) -> None:
        issues = self.problems()
        if issues:
            raise CaseError("invalid gas case:\n  " + "\n  ".join(issues))

    @property
    def steps(self) -> int:
        """Number of CFD steps to end_time."""
        return int(round(self.end_time / self.cfd_dt))

    def dictionary(self) -> str:
        """The body of ``system/caseParameters`` (OpenFOAM dictionary syntax)."""
        entries = {}
        for f in fields(self):
            if f.name in _STOOD_IN_FOR:
                continue
            value = getattr(self, f.name)
            if isinstance(value, str):
                value = foam_name(value) if f.metadata["allowed"].choices else f'"{value}"'
            entries[foam_name(f.name)] = value
        for entry, (_, derive) in DERIVED_ENTRIES.items():
            entries[entry] = derive(self)
        lines = [f"{key:<22}{_foam_value(value)};" for key, value in entries.items()]
        return "\n".join(lines) + "\n"


#: Entries the template takes in a form other than a field's: the entry's
#: name, the field it stands in for (None: beside the fields) and its value.
DERIVED_ENTRIES = {
    "gravityY": ("gravity", lambda gas: -gas.gravity),  # gravity acts in -y
    "pSolver": ("pressure_solver", lambda gas: gas.pressure_solver_name),
    "periodicY": (None, lambda gas: gas.riser == "periodic"),
}
_STOOD_IN_FOR = {name for name, _ in DERIVED_ENTRIES.values() if name}

#: Gas-side inputs of a pseudo-2D riser run (physics.md 1 and 3.3), SI units:
#: a field for each of TABLE_FIELDS (defaults, units and rules: the key
#: table's) and for each of _OWN_FIELDS.
GasCase = make_dataclass(
    "GasCase",
    [(f.name, f.type, field(default=f.default, metadata=f.metadata)) for f in fields(RunCase)
     if f.name in TABLE_FIELDS] + _OWN_FIELDS,
    bases=(_GasCaseBehaviour,), frozen=True)
GasCase.__module__ = __name__


def _foam_value(value) -> str:
    """A dictionary value: a switch as true or false, a word (already spelt)
    as it is, a number as Python's repr (every digit)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return value if isinstance(value, str) else repr(value)


def foam_name(text: str) -> str:
    """The dictionary's spelling of a key or of a choice's word: the parts
    between '_' or '-' joined, each after the first capitalised
    (cfd_write_every: cfdWriteEvery; semi-implicit: semiImplicit)."""
    first, *rest = text.replace("-", "_").split("_")
    return first + "".join(part[:1].upper() + part[1:] for part in rest)


def gas_case_of(case: RunCase) -> GasCase:
    """The gas case of a coupled run: every key the table sends to the gas
    with its value, and what a coupled run's gas takes beyond the keys."""
    values = {name: getattr(case, name) for name in TABLE_FIELDS}
    values.update(end_time=int(round(case.end_time / case.cfd_dt)) * case.cfd_dt,  # whole CFD steps
                  checkpoint_exchanges=case.checkpoint_exchanges, p_tolerance=COUPLED_P_TOLERANCE)
    return GasCase(**values)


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
    """The case's system/caseParameters (every input the gas side reads)."""
    path = Path(case_dir) / "system" / "caseParameters"
    path.write_text(_HEADER + case.dictionary())
    return path


def renew_dictionaries(case_dir: Path, case: GasCase) -> Path:
    """The template's dictionaries (system/, constant/: not the mesh, not
    the fields) copied anew into a case, and its parameters: a run resumed,
    extended or branched reads the dictionaries of the toolkit that
    continues it, so that one made before an entry was renamed still runs."""
    case_dir = Path(case_dir)
    for folder in ("system", "constant"):
        for source in sorted((paths.TEMPLATE_OPENFOAM / folder).rglob("*")):
            if source.is_file():
                target = case_dir / source.relative_to(paths.TEMPLATE_OPENFOAM)
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(source, target)
    return write_parameters(case_dir, case)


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
