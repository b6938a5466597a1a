"""OpenFOAM's own CFD-DEM solver as the peer a user would pick instead of
liggfoam: a DPMFoam case (Debian's /usr/bin/DPMFoam, colliding cloud) made
from a liggfoam case, with the same mesh, particles, material constants and
time steps as far as DPMFoam's models allow.

Template: cases/template/dpmfoam (numbers from system/caseParameters, the
mesh and gravity from the pcddFoam template). What differs is listed in
DIFFERENCES and goes with every benchmark result.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from ..base import paths
from ..models import contact, hertz_contact
from ..inputs.case import RunCase
from ..inputs.foam_case import _HEADER, copy_template, gas_case_of, run_tool

TEMPLATE_DPMFOAM = paths.CASES / "template" / "dpmfoam"
POISSON = 0.35              # not in physics.md; enters only through E* (the modulus is matched)
REFERENCE_SPEED = 1.0       # m/s: relative impact speed at which the contact times match

DIFFERENCES = (
    "contacts: Hertzian spring-dashpot (pairSpringSliderDashpot, b = 1.5) instead of the linear "
    "kn = 10 N/m; Young's modulus set so that the contact time equals the linear one at 1 m/s "
    "relative speed (longer below, shorter above), damping alpha so that e = 0.9 (integrated)",
    "collision sub-steps: DPMFoam picks them each step from the fastest particle "
    "(collisionResolutionSteps per estimated contact time) instead of the fixed DEM step",
    "no van der Waals cohesion (cohesionEnergyDensity is an overlap-area model, not Hamaker's)",
    "drag: WenYuDrag on the cell's particle volume fraction (DPMFoam's alpha.air, sphere volume "
    "over cell volume) instead of PCDD on each particle's own neighbourhood, and not PAF voidage",
    "walls: wallSpringSliderDashpot with the same modulus and damping; the feed and outlet "
    "recycling of physics.md 2 is not modelled (particles leave through the outlet and are gone)",
    "particles tracked in the 2-D plane of the one-cell-thick mesh (empty front and back)",
)


@dataclass(frozen=True)
class DpmParameters:
    youngs_modulus: float
    poissons_ratio: float
    damping_alpha: float
    collision_resolution_steps: int


def dpm_parameters(case: RunCase) -> DpmParameters:
    mat = case.material
    t_c = contact.contact_time(mat.kn, mat.mass / 2)
    matched = hertz_contact.matched_parameters(t_c, mat.mass, mat.diameter, mat.restitution, POISSON,
                                               REFERENCE_SPEED)
    return DpmParameters(matched["youngs_modulus"], POISSON, matched["alpha"],
                         max(1, round(t_c / case.dem_dt)))


def write_dpm_case(case_dir: Path, case: RunCase, *, force: bool = False) -> Path:
    """The DPMFoam case of a liggfoam case in case_dir (meshed), particles at
    the case's initial packing."""
    case.validate()
    case_dir = copy_template(TEMPLATE_DPMFOAM, case_dir, force=force)
    for shared in ("system/blockMeshDict", "constant/g"):
        shutil.copy(paths.TEMPLATE_OPENFOAM / shared, case_dir / shared)
    # the riser's ends the mesh includes (system/riserEnds/RISER/blockMesh)
    shutil.copytree(paths.TEMPLATE_OPENFOAM / "system" / "riserEnds", case_dir / "system" / "riserEnds")
    gas = gas_case_of(case)
    dpm = dpm_parameters(case)
    extra = {
        "nuGas": case.mu_gas / case.rho_gas,
        "particleDensity": case.density,
        "particleDiameter": case.diameter,
        "youngsModulus": dpm.youngs_modulus,
        "poissonsRatio": dpm.poissons_ratio,
        "dampingAlpha": dpm.damping_alpha,
        "restitution": case.restitution,
        "friction": case.friction,
        "collisionResolutionSteps": dpm.collision_resolution_steps,
    }
    lines = "".join(f"{k:<26}{v!r};\n" for k, v in extra.items())
    (case_dir / "system" / "caseParameters").write_text(_HEADER + gas.dictionary() + lines)
    x, y = case.initial_packing()
    z = case.diameter / 2
    rows = "\n".join(f"({float(a)!r} {float(b)!r} {z!r})" for a, b in zip(x, y))
    (case_dir / "constant" / "kinematicCloudPositions").write_text(
        "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n"
        "    object kinematicCloudPositions;\n}\n" + f"{len(x)}\n(\n{rows}\n)\n")
    run_tool(case_dir, ["blockMesh"], "blockMesh")
    return case_dir


def run_dpmfoam(case_dir: Path) -> Path:
    """Run Debian's DPMFoam on the case; returns its log."""
    return run_tool(case_dir, ["DPMFoam"], "DPMFoam")
