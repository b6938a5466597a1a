"""Pieces of LIGGGHTS input scripts for the pseudo-2D riser (physics.md 1, 3.4).

The slab is one particle diameter thick in z with the particle centres in
its mid-plane; z is a fixed boundary (a periodic z would make every particle
touch its own image), z force and velocity are zeroed, and the
walls are of atom type 2 so that particle-wall contacts get their own
damping (see :mod:`liggfoam.models.contact`).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..models import contact

PARTICLE_TYPE, WALL_TYPE = 1, 2


@dataclass(frozen=True)
class Material:
    """Particles and contacts of physics.md 1."""
    diameter: float = 54e-6
    density: float = 930.0
    kn: float = 10.0
    kt: float = 10.0
    restitution: float = 0.9
    friction: float = 0.3
    # constant directional torque rolling resistance (LIGGGHTS's cdt),
    # torque mu_r R_eff F_n against the relative rolling; 0: none (the
    # study's contact: torque from the tangential force only)
    rolling_friction: float = 0.0

    @property
    def contact_model(self) -> str:
        """The granular model keywords of pair gran and fix wall/gran."""
        return ("model hooke/stiffness tangential history"
                + (" rolling_friction cdt" if self.rolling_friction > 0 else ""))

    @property
    def mass(self) -> float:
        return contact.sphere_mass(self.diameter, self.density)

    def gammas(self) -> tuple[float, float]:
        """gamman for particle-particle (m_eff = m/2) and particle-wall (m_eff = m)."""
        return (contact.hooke_gamma(self.restitution, self.kn, self.mass / 2),
                contact.hooke_gamma(self.restitution, self.kn, self.mass))


def header(width: float, height: float, material: Material, *, newton: str = "off",
           skin: float | None = None, ghost_reach: float | None = None,
           pair_reach: float | None = None, periodic_y: bool = False) -> str:
    """atom style, box (the riser as a slab), neighbour settings, contact
    properties for two atom types. Tangential damping uses the same gamma.

    ``pair_reach``: the largest centre distance of a pair force (the
    diameter, plus the vdW cut-off gap where there is one; default the
    diameter). LIGGGHTS's bins are then that plus the skin wide, not half
    of it: in a slab one bin thick its stencil spans five bins across the
    slab whatever the bin size, and bins of the full cut-off visit 45 bins
    per atom instead of 125 (measured on a moving riser of case 1: the
    neighbour builds 30 % faster).

    ``ghost_reach``: how far beyond its sub-domain a rank must see particles
    (3h for fix pcdd/drag). LIGGGHTS sends granular ghosts only within half
    the ghost cut-off (plus half the skin and the radius), so the cut-off
    written is twice the reach.

    ``periodic_y``: y is a periodic boundary (a periodic riser)."""
    thickness = material.diameter
    g_pp, g_pw = material.gammas()
    skin = 0.5 * material.diameter if skin is None else skin
    bin_size = (material.diameter if pair_reach is None else pair_reach) + skin
    comm = "communicate     single vel yes" + (f" cutoff {2.0 * ghost_reach!r}" if ghost_reach else "")

    def pair_matrix(pp, pw):
        # type pairs 1-1, 1-2, 2-1, 2-2 (walls never touch walls)
        return f"{pp!r} {pw!r} {pw!r} {pw!r}"

    return f"""\
atom_style      granular
atom_modify     map array
boundary        f {"p" if periodic_y else "f"} f
newton          {newton}
{comm}
units           si
region          domain block 0 {width!r} 0 {height!r} 0 {thickness!r} units box
create_box      2 domain
neighbor        {skin!r} bin
neigh_modify    delay 0 binsize {bin_size!r}

fix             kn all property/global kn peratomtypepair 2 {pair_matrix(material.kn, material.kn)}
fix             kt all property/global kt peratomtypepair 2 {pair_matrix(material.kt, material.kt)}
fix             gn all property/global gamman peratomtypepair 2 {pair_matrix(g_pp, g_pw)}
fix             gt all property/global gammat peratomtypepair 2 {pair_matrix(g_pp, g_pw)}
fix             mu all property/global coefficientFriction peratomtypepair 2 {pair_matrix(material.friction, material.friction)}
""" + (f"fix             mur all property/global coefficientRollingFriction peratomtypepair 2 "
       f"{pair_matrix(material.rolling_friction, material.rolling_friction)}\n"
       if material.rolling_friction > 0 else "")


def walls(width: float, height: float, material: Material, *, top: bool = True, bottom: bool = True,
          store_force: bool = False) -> str:
    """Granular walls of type 2 on the riser's sides, (bottom) and (top);
    ``store_force``: each keeps the force it exerts on each particle
    (LIGGGHTS's per-atom f_force_wallN), for a momentum balance.

    No walls on the slab faces: the centres stay in the mid-plane of a slab
    one diameter thick (pseudo_2d), so a particle only ever touches them at
    zero overlap, where they exert no force; yet each would test every
    particle every step (measured: two z-plane walls cost a third of the DEM
    step of case 1, with identical trajectories without them)."""
    planes = [("xplane", 0.0), ("xplane", width)]
    if bottom:
        planes.append(("yplane", 0.0))
    if top:
        planes.append(("yplane", height))
    return "".join(
        f"fix             wall{n} all wall/gran {material.contact_model} "
        f"primitive type {WALL_TYPE} {kind} {pos!r}{' store_force yes' if store_force else ''}\n"
        for n, (kind, pos) in enumerate(planes))


def pseudo_2d() -> str:
    """Keep particle centres in the mid-plane: zero z force (after all other
    forces) and z velocity."""
    return ("fix             planar all setforce NULL NULL 0.0\n"
            "velocity        all set NULL NULL 0.0 units box\n")


def create_particles(x, y, material: Material) -> str:
    """create_atoms lines for particles at (x, y) in the mid-plane."""
    z = 0.5 * material.diameter
    lines = [f"create_atoms    {PARTICLE_TYPE} single {xi!r} {yi!r} {z!r} units box\n"
             for xi, yi in zip(map(float, x), map(float, y))]
    lines.append(f"set             type {PARTICLE_TYPE} diameter {material.diameter!r} "
                 f"density {material.density!r}\n")
    return "".join(lines)
