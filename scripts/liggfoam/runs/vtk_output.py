"""VTK files of a run for ParaView (dump_format "text"), written while it runs: one unstructured
grid per particle snapshot (vertices with velocity, eps_i, radius, drag) and
one per gas write (quad cells with eps, eps2D, U, p in Pa, Fp), the gas from
t = 0 (its start and the initial packing's porosity), each series tied
together by a .pvd collection so ParaView plays it as a time series. What
every array is and its unit: vtk/fields.json.
ParaView's own OpenFOAM reader opens RUN_DIR/cfd/case.foam.

Files: RUN_DIR/vtk/particles_STEP.vtu, vtk/gas_TIME.vtu, vtk/particles.pvd,
vtk/gas.pvd. Conversion is incremental: a snapshot already converted is not
rewritten, so the launcher calls :func:`convert_new` every few seconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np

from ..base.atomic_files import replacing, write_text
from ..models import kernels
from . import run_outputs


#: What every array of the VTK files is, and its unit: vtk/fields.json.
#: (Not in the files themselves: VTK keeps text as String arrays, which
#: meshio cannot read.)
FIELDS = {
    "particles_STEP.vtu": {
        "id": ["-", "the particle's LIGGGHTS id"],
        "velocity": ["m/s", "the particle's velocity"],
        "radius": ["m", "the particle's radius"],
        "eps_i": ["-", "the particle's PCDD porosity"],
        "drag": ["N", "the gas's drag on the particle"]},
    "gas_TIME.vtu": {
        "eps": ["-", "3D porosity (from the particle area porosity eps2D)"],
        "eps2D": ["-", "particle area porosity of the slab"],
        "U": ["m/s", "interstitial gas velocity (the superficial one is eps U)"],
        "p": ["Pa", "pressure (pcddFoam's kinematic pressure times rho_g)"],
        "p_kinematic": ["m2/s2", "pcddFoam's p / rho_g"],
        "Fp": ["N/m3", "the gas's force on the particles per unit volume (the gas feels -Fp)"]},
}


def write_mesh(mesh: meshio.Mesh, path: Path) -> None:
    """One VTU file, whole or not at all."""
    # A reader (ParaView, the report) never sees half a file, and two
    # converters at once (the launcher, a post) never write into one.
    with replacing(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu", binary=True, compression=None)


def particle_mesh(parts: run_outputs.Particles, mid_plane: float) -> meshio.Mesh:
    """The particles at the slab's mid-plane z = d_p / 2, where LIGGGHTS holds
    their centres (the gas mesh of cfd/case.foam spans 0 to d_p)."""
    n = len(parts)
    points = np.column_stack([parts["x"], parts["y"], np.full(n, mid_plane)])
    zeros = np.zeros(n)
    data = {
        "id": parts["id"].astype(np.int64),
        "velocity": np.column_stack([parts["vx"], parts["vy"], zeros]),
        "radius": parts["radius"],
        "eps_i": parts["eps"],
        "drag": np.column_stack([parts["drag_x"], parts["drag_y"], zeros]),
    }
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    return meshio.Mesh(points, cells, point_data=data)


def grid_mesh(nx: int, ny: int, width: float, height: float, z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Points and quads of the riser's nx x ny cells at height z, quad k = i + nx j."""
    xs, ys = np.linspace(0, width, nx + 1), np.linspace(0, height, ny + 1)
    gx, gy = np.meshgrid(xs, ys)
    points = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    i, j = i.ravel(), j.ravel()
    corner = j * (nx + 1) + i
    quads = np.column_stack([corner, corner + 1, corner + nx + 2, corner + nx + 1])
    return points, quads


def gas_mesh(cells: run_outputs.CellFields, case) -> meshio.Mesh:
    ny, nx = cells.eps.shape
    points, quads = grid_mesh(nx, ny, case.width, case.height, case.diameter / 2)  # the particles' plane
    data = {"eps": [cells.eps.ravel()], "U": [cells.u.reshape(-1, 3)], "p": [case.rho_gas * cells.p.ravel()],
            "p_kinematic": [cells.p.ravel()]}
    if cells.eps2d is not None:
        data["eps2D"] = [cells.eps2d.ravel()]
    if cells.fp is not None:
        data["Fp"] = [cells.fp.reshape(-1, 3)]
    return meshio.Mesh(points, [("quad", quads)], cell_data=data)


def initial_gas(run_dir: Path, case) -> run_outputs.CellFields:
    """The gas at t = 0 as pcddFoam starts it: its 0/ fields, and the porosity
    of the initial packing (PAF, as at the first exchange)."""
    x, y = case.initial_packing()
    solid = kernels.paf_solid_fraction(x, y, case.diameter / 2, np.linspace(0, case.width, case.nx + 1),
                                       np.linspace(0, case.height, case.ny + 1)).T
    eps2d = 1.0 - solid
    start = run_outputs.read_cells(Path(run_dir) / "cfd" / "0", case.nx, case.ny)
    return run_outputs.CellFields(0.0, kernels.eps3d_from_eps2d(eps2d, case.eps_min), start.u, start.p, eps2d,
                                np.zeros((case.ny, case.nx, 3)))


def _write_pvd(path: Path, entries: list[tuple[float, str]]) -> None:
    rows = "\n".join(f'    <DataSet timestep="{t:.9g}" part="0" file="{name}"/>' for t, name in entries)
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{rows}\n  </Collection>\n</VTKFile>\n")
    write_text(path, text)


def convert_new(run_dir: Path, case=None) -> int:
    """Convert every complete snapshot and gas time without a VTK file yet;
    rewrite the .pvd collections. Returns the number of files written."""
    run_dir = Path(run_dir)
    case = case or run_outputs.load_inputs(run_dir)
    if case.dump_format != "text":
        return 0  # ParaView reads series.xdmf (time_series.py)
    out = run_dir / "vtk"
    out.mkdir(exist_ok=True)
    written = 0
    particles = []
    for step, path in run_outputs.complete_snapshots(run_dir):
        target = out / f"particles_{step}.vtu"
        if not target.exists():
            write_mesh(particle_mesh(run_outputs.read_particles(path, case.dem_dt), case.diameter / 2), target)
            written += 1
        particles.append((step * case.dem_dt, target.name))
    gas = []
    start = out / "gas_0.vtu"
    if not start.exists() and (run_dir / "cfd" / "0" / "U").is_file():
        write_mesh(gas_mesh(initial_gas(run_dir, case), case), start)
        written += 1
    if start.exists():
        gas.append((0.0, start.name))
    for time, folder in run_outputs.complete_field_times(run_dir):
        target = out / f"gas_{folder.name}.vtu"
        if not target.exists():
            cells = run_outputs.read_cells(folder, case.nx, case.ny)
            write_mesh(gas_mesh(cells, case), target)
            written += 1
        gas.append((time, target.name))
    if not (out / "fields.json").exists():
        write_text(out / "fields.json", json.dumps({"units and meaning of every array": FIELDS}, indent=1) + "\n")
    if written or not (out / "particles.pvd").exists():
        _write_pvd(out / "particles.pvd", particles)
        _write_pvd(out / "gas.pvd", gas)
    return written
