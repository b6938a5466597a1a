"""The pseudo-2D slab (liggfoam.inputs.liggghts_pieces): particle centres stay in
the mid-plane of a slab one diameter thick, so walls on the slab faces
would touch every particle at zero overlap and exert nothing. The toolkit
leaves them out for speed; this checks that a dense, colliding, cohesive bed
moves bit for bit the same with them."""

from __future__ import annotations

from liggfoam.models import kernels
from liggfoam.inputs.liggghts_pieces import Material, WALL_TYPE, create_particles, header, pseudo_2d, walls

from liggghts_runs import run_liggghts

MAT = Material()
D, L = 1.0e-3, 2.0e-3


def _bed(slab_walls: bool) -> str:
    x, y = kernels.random_packing(300, D, L, MAT.diameter, seed=4)  # 46 % solid area
    faces = "".join(f"fix             face{n} all wall/gran model hooke/stiffness tangential history "
                    f"primitive type {WALL_TYPE} zplane {z!r}\n" for n, z in enumerate((0.0, MAT.diameter)))
    return (header(D, L, MAT)
            + f"pair_style      hybrid/overlay gran model hooke/stiffness tangential history vdw/hamaker 1e-20 h0 {kernels.H0!r}\n"
              "pair_coeff      * * gran\npair_coeff      * * vdw/hamaker\n"
            + walls(D, L, MAT) + (faces if slab_walls else "") + "timestep        2.5e-7\n"
            + create_particles(x, y, MAT)
            + "fix             gravity all gravity 9.81 vector 0.0 -1.0 0.0\n"
            + "fix             integrate all nve/sphere\n" + pseudo_2d()
            + "dump            d all custom 4000 bed.dump id x y z vx vy omegaz\n"
              'dump_modify     d format "%d %.17g %.17g %.17g %.17g %.17g %.17g" sort id\n'
            + "run             4000\n")


def test_slab_face_walls_change_nothing(tmp_path):
    dumps = []
    for with_faces in (True, False):
        folder = tmp_path / ("with" if with_faces else "without")
        folder.mkdir()
        run_liggghts(folder, _bed(with_faces))
        dumps.append((folder / "bed.dump").read_text())
    assert dumps[0] == dumps[1]
    last = dumps[1].split("ITEM: ATOMS")[-1].splitlines()[1:]
    assert all(float(row.split()[3]) == MAT.diameter / 2 for row in last)  # still in the mid-plane
    moved = sum(abs(float(a.split()[5])) > 1e-6 for a in last)
    assert moved > 100, "the bed should be falling and colliding"
