"""The run's time-series file: RUN_DIR/series.h5, with series.xdmf beside it.

HDF5, because it is what the field's other tools read without a converter
(h5py, xarray, MATLAB, ParaView and VisIt through the XDMF index) and it
appends in place: the launcher adds each particle snapshot and gas write
while the run goes, in HDF5's single-writer/multiple-reader mode (SWMR), so
a notebook or ``liggfoam post`` reads what is complete while it runs, and a
launcher killed mid-run leaves a file whose stored records a reader still
gets whole. netCDF through xarray was the other candidate; its model (fixed
dimensions per variable) does not hold snapshots whose particle count
changes as the feed runs.

Layout (every array with ``units`` and ``long_name`` attributes):

    /particles/step, time, start, count     (T,) one row per snapshot
    /particles/<column>                      (R,) every snapshot's rows one
                                             after the other: snapshot k is
                                             rows start[k] .. start[k]+count[k]
                                             sorted by id (the columns of
                                             run_outputs.PARTICLE_UNITS, and z:
                                             the slab's mid-plane, for ParaView)
    /gas/time                                (G,) t = 0 (the start) and every write
    /gas/eps, eps2D, p                       (G, ny, nx) cell values, row j = height
    /gas/U, Fp                               (G, ny, nx, 3)
    /gas/node_points                         ((ny+1)(nx+1), 3) the cells' corners

series.xdmf indexes both as temporal collections (hyperslabs of the
arrays) for ParaView's XDMF reader. With ``dump_format = "hdf5"`` (the
default) a LIGGGHTS text snapshot is deleted once it is in the file (made
durable first), and no VTK files are written; the gas stays in pcddFoam's
time folders as well, which restarts and ParaView's OpenFOAM reader use.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from ..base.atomic_files import replacing, write_text
from ..inputs import dem_input
from . import run_outputs, vtk_output
from .series_file import INDEX_ARRAYS, SERIES_FILE, XDMF_FILE, StoredSnapshot, open_to_read, series_path, \
    stored_snapshots

#: The gas arrays: name -> components; unit and meaning from the VTK table
#: (vtk_output.FIELDS), p in Pa.
GAS_ARRAYS = {"eps": 1, "eps2D": 1, "U": 3, "p": 1, "Fp": 3}
_ROW_CHUNK = 4096  # rows: 32 kB a column


def particle_columns() -> list[str]:
    """The stored columns: the dump's (readers' names), then z."""
    return [run_outputs.DUMP_NAMES.get(c, c) for c in dem_input.DUMP_COLUMNS] + ["z"]


# --- writing -------------------------------------------------------------------

class SeriesWriter:
    """Appends a run's snapshots and gas writes to its series file; one per
    run leg, held open by the launcher (the only writer)."""

    def __init__(self, path: Path, case):
        self.path, self.case = Path(path), case
        fresh = not self.path.exists() or self.path.stat().st_size == 0  # (an empty temporary: a cut's)
        self.file = h5py.File(self.path, "w" if fresh else "a", libver="latest")
        if fresh:
            self._create()
        self.file.swmr_mode = True
        parts = self.file["particles"]
        self.steps = set(int(s) for s in parts["step"][:])
        self.gas_times = [float(t) for t in self.file["gas/time"][:]]

    def _create(self) -> None:
        case, f = self.case, self.file
        f.attrs.update(case=case.name, software="liggfoam", dem_dt=case.dem_dt, nx=case.nx, ny=case.ny,
                       width=case.width, height=case.height)
        parts = f.create_group("particles")
        for name, (dtype, unit, meaning) in INDEX_ARRAYS.items():
            _extensible(parts, name, (), dtype, unit, meaning, 256)
        for name in particle_columns():
            unit, meaning = run_outputs.PARTICLE_UNITS.get(name, ("m", "the slab's mid-plane (ParaView's z)"))
            _extensible(parts, name, (), "i8" if name == "id" else "f8", unit, meaning, _ROW_CHUNK)
        gas = f.create_group("gas")
        _extensible(gas, "time", (), "f8", "s", "the gas's time", 256)
        units = vtk_output.FIELDS["gas_TIME.vtu"]
        for name, width in GAS_ARRAYS.items():
            tail = (case.ny, case.nx) + ((width,) if width > 1 else ())
            _extensible(gas, name, tail, "f8", *units[name], 1)
        points, _ = vtk_output.grid_mesh(case.nx, case.ny, case.width, case.height, case.diameter / 2)
        nodes = gas.create_dataset("node_points", data=points)
        nodes.attrs.update(units="m", long_name="the cells' corners, x fastest, at the slab's mid-plane")

    def close(self) -> None:
        if self.file.id.valid:
            self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def append_snapshot(self, parts: run_outputs.Particles) -> None:
        group = self.file["particles"]
        start, n = group["id"].shape[0], len(parts)
        columns = dict(parts.columns, z=np.full(n, self.case.diameter / 2))
        for name in particle_columns():
            data = group[name]
            data.resize((start + n,))
            data[start:] = columns[name]
        for name, value in (("step", parts.step), ("time", parts.time), ("start", start), ("count", n)):
            data = group[name]
            data.resize((data.shape[0] + 1,))
            data[-1] = value
        self.steps.add(parts.step)

    def append_gas(self, cells: run_outputs.CellFields) -> None:
        # eps2D, Fp: NaN for runs made before pcddFoam wrote them
        self.append_gas_arrays(cells.time, {"eps": cells.eps, "eps2D": _or_nan(cells.eps2d, cells.eps),
                                            "U": cells.u, "p": self.case.rho_gas * cells.p,
                                            "Fp": _or_nan(cells.fp, cells.u)})

    def append_gas_arrays(self, time: float, arrays: dict[str, np.ndarray]) -> None:
        """One gas time as the file holds it (GAS_ARRAYS, p in Pa)."""
        group = self.file["gas"]
        k = group["time"].shape[0]
        for name, value in (("time", time), *((name, arrays[name]) for name in GAS_ARRAYS)):
            data = group[name]
            data.resize((k + 1,) + data.shape[1:])
            data[k] = value
        self.gas_times.append(time)

    def make_durable(self) -> None:
        """Flush the appended records to the disk: after this a text snapshot
        stored in the file may be deleted."""
        for group in ("particles", "gas"):
            for data in self.file[group].values():
                data.flush()
        self.file.flush()
        os.fsync(self.file.id.get_vfd_handle())

    def store_new(self, run_dir: Path, *, finished: bool) -> int:
        """Append every complete text snapshot and gas time not yet in the
        file, in time order, make them durable, delete the stored text
        snapshots and rewrite the XDMF index. Returns the number stored."""
        run_dir, case = Path(run_dir), self.case
        texts = run_outputs.snapshot_files(run_dir)
        texts = texts if finished else texts[:-1]
        added = 0
        for step, path in texts:
            if step not in self.steps:
                self.append_snapshot(run_outputs.read_particles(path, case.dem_dt))
                added += 1
        if not self.gas_times and (run_dir / "cfd" / "0" / "U").is_file():
            self.append_gas(vtk_output.initial_gas(run_dir, case))
            added += 1
        gas = run_outputs.field_times(run_dir)
        latest = self.gas_times[-1] if self.gas_times else -1.0
        for time, folder in gas if finished else gas[:-1]:
            if time > latest * (1 + 1e-12):
                self.append_gas(run_outputs.read_cells(folder, case.nx, case.ny))
                added += 1
        if texts or added or not (run_dir / XDMF_FILE).exists():
            self.make_durable()
            write_xdmf(run_dir, self.file)
        for _, path in texts:  # in the file, durably: the text copy goes
            path.unlink(missing_ok=True)
        return added


def _or_nan(values, like: np.ndarray) -> np.ndarray:
    return np.full_like(like, np.nan) if values is None else values


def _extensible(group, name: str, tail: tuple, dtype: str, unit: str, meaning: str, chunk: int):
    data = group.create_dataset(name, shape=(0,) + tail, maxshape=(None,) + tail, dtype=dtype,
                                chunks=(chunk,) + tail)
    data.attrs.update(units=unit, long_name=meaning)
    return data


def cut(run_dir: Path, case, step: int, gas_time: float, into: Path) -> None:
    """Set aside what the series file holds from DEM step ``step`` and after
    gas time ``gas_time`` on (a resume or a branch from a checkpoint): the
    rest becomes RUN_DIR/series.h5 again, what is cut INTO/series.h5."""
    path = series_path(run_dir)
    if not path.is_file():
        return
    later = gas_time * (1 + 1e-9)
    snapshots = stored_snapshots(run_dir)
    with open_to_read(path) as f:
        gas = f["gas"]
        times = gas["time"][:]
        fields = [(float(t), {name: gas[name][k] for name in GAS_ARRAYS}) for k, t in enumerate(times)]
    kept = [s for s_step, s in snapshots if s_step < step]
    gone = [s for s_step, s in snapshots if s_step >= step]
    if gone or any(t > later for t, _ in fields):
        into.mkdir(parents=True, exist_ok=True)
        _copy_into(into / SERIES_FILE, case, gone, [g for g in fields if g[0] > later])
    with replacing(path, durable=True) as tmp:
        _copy_into(Path(tmp), case, kept, [g for g in fields if g[0] <= later])
    with open_to_read(path) as f:
        write_xdmf(run_dir, f)


def _copy_into(target: Path, case, snapshots: list[StoredSnapshot], fields: list) -> None:
    with SeriesWriter(target, case) as out:
        for snapshot in snapshots:
            out.append_snapshot(run_outputs.read_particles(snapshot, case.dem_dt))
        for time, arrays in fields:
            out.append_gas_arrays(time, arrays)
        out.make_durable()


# --- the XDMF index ---------------------------------------------------------------

def _hdf(name: str, dims: tuple, dtype) -> str:
    kind = "Int" if np.issubdtype(dtype, np.integer) else "Float"
    return (f'<DataItem Dimensions="{" ".join(map(str, dims))}" NumberType="{kind}" Precision="8" '
            f'Format="HDF">{SERIES_FILE}:{name}</DataItem>')


def _slab(name: str, full: tuple, start: tuple, count: tuple, dtype, shape: tuple | None = None) -> str:
    """The hyperslab start/count (stride 1) of dataset ``name``, seen with
    ``shape`` (default: ``count``; a gas time drops its leading 1, as
    ParaView's reader wants a cell array shaped as the mesh)."""
    rank = len(full)
    block = " ".join(map(str, start)) + " " + " ".join(["1"] * rank) + " " + " ".join(map(str, count))
    dims = " ".join(map(str, shape or count))
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{dims}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 {rank}" Format="XML">{block}</DataItem>{_hdf(name, full, dtype)}</DataItem>')


def write_xdmf(run_dir: Path, f: h5py.File) -> Path:
    """RUN_DIR/series.xdmf: the particles and the gas as temporal collections
    of hyperslabs of the series file's arrays."""
    parts, gas = f["particles"], f["gas"]
    rows = parts["id"].shape[0]
    steps, times, starts, counts = (parts[name][:] for name in ("step", "time", "start", "count"))
    lines = ['<?xml version="1.0" ?>', '<Xdmf Version="3.0">', ' <Domain>',
             '  <Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
    columns = [name for name in particle_columns() if name in parts]
    for k in np.argsort(steps, kind="stable"):
        t, start, n = float(times[k]), int(starts[k]), int(counts[k])
        lines.append(f'   <Grid Name="particles" GridType="Uniform"><Time Value="{t:.12g}"/>')
        lines.append(f'    <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1"/>')
        xyz = "".join(_slab(f"/particles/{c}", (rows,), (start,), (n,), parts[c].dtype) for c in ("x", "y", "z"))
        lines.append(f'    <Geometry GeometryType="X_Y_Z">{xyz}</Geometry>')
        for c in columns:
            if c in ("x", "y", "z"):
                continue
            lines.append(f'    <Attribute Name="{c}" AttributeType="Scalar" Center="Node">'
                         f'{_slab(f"/particles/{c}", (rows,), (start,), (n,), parts[c].dtype)}</Attribute>')
        lines.append('   </Grid>')
    lines += ['  </Grid>', '  <Grid Name="gas" GridType="Collection" CollectionType="Temporal">']
    nodes = gas["node_points"]
    ny, nx = gas["eps"].shape[1:3]
    for k, t in enumerate(gas["time"][:]):
        lines.append(f'   <Grid Name="gas" GridType="Uniform"><Time Value="{float(t):.12g}"/>')
        lines.append(f'    <Topology TopologyType="2DSMesh" Dimensions="{ny + 1} {nx + 1}"/>')
        lines.append(f'    <Geometry GeometryType="XYZ">{_hdf("/gas/node_points", nodes.shape, nodes.dtype)}</Geometry>')
        for name, width in GAS_ARRAYS.items():
            data = gas[name]
            tail = (width,) if width > 1 else ()
            kind = "Vector" if width > 1 else "Scalar"
            slab = _slab(f"/gas/{name}", data.shape, (k, 0, 0) + (0,) * len(tail), (1, ny, nx) + tail, data.dtype,
                         (ny, nx) + tail)
            lines.append(f'    <Attribute Name="{name}" AttributeType="{kind}" '
                         f'Center="Cell">{slab}</Attribute>')
        lines.append('   </Grid>')
    lines += ['  </Grid>', ' </Domain>', '</Xdmf>', '']
    path = Path(run_dir) / XDMF_FILE
    write_text(path, "\n".join(lines))
    return path
