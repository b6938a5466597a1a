"""A run folder as data for a notebook: ``liggfoam.open_run(RUN_DIR)``.

    run = liggfoam.open_run("runs/c1")
    run.inputs                 # pandas DataFrame: value, unit, meaning of every input
    run.status                 # complete, stopped, failed, interrupted, running, unfinished
    gas = run.gas()            # xarray Dataset (time, y, x): eps_3D, eps_2D, U, p [Pa], Fp
    run.particles(0.01)        # pyvista PolyData of the snapshot at t = 0.01 s
    run.particles()            # pyvista MultiBlock of every snapshot, one block per time
    run.post()                 # the post-processed tables: name -> pandas DataFrame

The gas Dataset is lazy: a time's fields are read from pcddFoam's time
folder when a value of that time is asked for, so opening a long run costs
nothing until it is indexed. On a run that is still going (or was cut
short) everything holds what is complete: the particle snapshots and the
gas times of run_outputs.complete_snapshots / complete_field_times. Units
and meanings come from the tables that document the VTK files
(vtk_output.FIELDS) and the case keys (RunCase's metadata), not from here.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import xarray as xr
from xarray.backends import BackendArray
from xarray.core import indexing

from ..runs import run_outputs, vtk_output
from ..inputs.case import RunCase
from ..inputs.case_file import key_table
from ..runs.run_status import run_state

#: The Dataset's variables: name -> (the VTK array of vtk_output.FIELDS
#: whose unit and meaning it has, its number of components).
GAS_VARIABLES = {"eps_3D": ("eps", 1), "eps_2D": ("eps2D", 1), "U": ("U", 3), "p": ("p", 1), "Fp": ("Fp", 3)}

#: The unit of a post table's column, from its name's ending (docs/outputs.md
#: spells the units into the names); the longest matching ending wins.
COLUMN_UNITS = {"_kg_m2s": "kg/(m2 s)", "_m_s": "m/s", "_s_m": "s/m", "_Pa_m": "Pa/m", "_Pa": "Pa",
                "_m2": "m2", "_kg": "kg", "_N": "N", "_m": "m", "_s": "s"}
#: Tables whose unnamed columns have a unit of their own.
TABLE_UNITS = {"force_budget": "m g (the particle's weight)"}


def column_unit(table: str, column: str) -> str:
    for ending in sorted(COLUMN_UNITS, key=len, reverse=True):
        if column.endswith(ending):
            return COLUMN_UNITS[ending]
    if table in TABLE_UNITS and column not in ("group", "class", "share"):
        return TABLE_UNITS[table]
    return "-"


class Run:
    """One run folder, read as it is now (see the module's docstring)."""

    def __init__(self, run_dir: Path):
        self.path = Path(run_dir)
        self.case: RunCase = run_outputs.load_inputs(self.path)  # FileNotFoundError: not a run folder

    def __repr__(self) -> str:
        return f"<liggfoam Run {self.path} ({self.case.name}): {self.status}>"

    # -- what it is ------------------------------------------------------------

    @property
    def inputs(self):
        """Every input the run was made with: value, unit and meaning by key."""
        import pandas as pd
        rows = {key["name"]: {"value": getattr(self.case, key["name"]), "unit": key["unit"], "meaning": key["meaning"]}
                for key in key_table()}
        return pd.DataFrame.from_dict(rows, orient="index")

    @property
    def status(self) -> str:
        return run_state(self.path)

    @property
    def summary(self) -> dict | None:
        """summary.json (None while the first leg runs)."""
        return run_outputs.load_summary(self.path)

    # -- the gas ---------------------------------------------------------------

    def gas_times(self) -> np.ndarray:
        return np.array([t for t, _ in run_outputs.complete_field_times(self.path)])

    def gas(self):
        """The gas cell fields as an xarray Dataset over (time, y, x) (and
        ``component`` x, y, z for U and Fp), cell centres as coordinates in
        m, time in s; each variable's ``units`` and ``long_name`` attributes.
        Lazily loaded: a time folder is read when it is indexed."""
        times = run_outputs.complete_field_times(self.path)
        case = self.case
        reader = _GasReader(tuple(folder for _, folder in times), case.nx, case.ny, case.rho_gas)
        present = reader.present() if times else set(GAS_VARIABLES)
        variables = {}
        for name, (vtk_name, width) in GAS_VARIABLES.items():
            if name not in present:
                continue  # eps_2D and Fp: not in runs made before they were written
            dims = ("time", "y", "x") + (("component",) if width > 1 else ())
            shape = (len(times), case.ny, case.nx) + ((width,) if width > 1 else ())
            unit, meaning = vtk_output.FIELDS["gas_TIME.vtu"][vtk_name]
            data = indexing.LazilyIndexedArray(_GasArray(reader, name, shape))
            variables[name] = xr.Variable(dims, data, attrs={"units": unit, "long_name": meaning})
        dx, dy = case.width / case.nx, case.height / case.ny
        coords = {"time": ("time", np.array([t for t, _ in times]), {"units": "s", "long_name": "gas time"}),
                  "y": ("y", (np.arange(case.ny) + 0.5) * dy, {"units": "m", "long_name": "cell centre, height"}),
                  "x": ("x", (np.arange(case.nx) + 0.5) * dx, {"units": "m", "long_name": "cell centre, across"}),
                  "component": ("component", ["x", "y", "z"])}
        return xr.Dataset(variables, coords=coords,
                          attrs={"run": str(self.path), "case": case.name, "status": self.status})

    # -- the particles ---------------------------------------------------------

    def _snapshots(self) -> tuple[np.ndarray, list[tuple[int, Path]]]:
        snapshots = run_outputs.complete_snapshots(self.path)
        return np.array([step * self.case.dem_dt for step, _ in snapshots]), snapshots

    def particles_times(self) -> np.ndarray:
        """The times [s] of the complete particle snapshots."""
        return self._snapshots()[0]

    def particles(self, t: float | None = None):
        """The snapshot at time ``t`` [s] as a pyvista PolyData (points at the
        slab's mid-plane, the arrays of vtk/fields.json), or with no ``t`` a
        MultiBlock of every complete snapshot, its blocks named by time."""
        import pyvista as pv
        times, snapshots = self._snapshots()
        if t is None:
            return pv.MultiBlock({f"t={time:.9g}": self._polydata(path) for time, (_, path) in zip(times, snapshots)})
        if not len(times):
            raise LookupError(f"{self.path}: no complete particle snapshot yet")
        k = int(np.argmin(np.abs(times - t)))
        interval = self.case.dump_every * self.case.dem_dt
        if abs(times[k] - t) > interval / 2 + 1e-12:
            raise LookupError(f"{self.path}: no particle snapshot at t = {t:g} s (snapshots every {interval:g} s, "
                              f"{times[0]:g} to {times[-1]:g} s)")
        return self._polydata(snapshots[k][1])

    def _polydata(self, path: Path):
        import pyvista as pv
        parts = run_outputs.read_particles(path, self.case.dem_dt)
        mesh = vtk_output.particle_mesh(parts, self.case.diameter / 2)  # the VTK files' arrays, one home
        poly = pv.PolyData(mesh.points)
        for name, values in mesh.point_data.items():
            poly.point_data[name] = values
        poly.field_data["time"] = [parts.time]
        poly.field_data["step"] = [parts.step]
        return poly

    # -- post-processing -------------------------------------------------------

    def post(self) -> dict:
        """post/*.csv as pandas DataFrames by table name (``gs``, ``radial_profile``,
        ...; docs/outputs.md), each with ``attrs["units"]`` by column."""
        import pandas as pd
        folder = self.path / "post"
        if not (folder / "summary.json").is_file():
            raise FileNotFoundError(f"{self.path}: not post-processed (liggfoam post {self.path})")
        tables = {}
        for csv in sorted(folder.glob("*.csv")):
            frame = pd.read_csv(csv)
            frame.attrs["units"] = {c: column_unit(csv.stem, c) for c in frame.columns}
            tables[csv.stem] = frame
        return tables

    def post_summary(self) -> dict:
        """post/summary.json: every statistic of the run (docs/outputs.md)."""
        path = self.path / "post" / "summary.json"
        if not path.is_file():
            raise FileNotFoundError(f"{self.path}: not post-processed (liggfoam post {self.path})")
        return json.loads(path.read_text())


def open_run(run_dir: Path) -> Run:
    """A run folder (finished, stopped or running) as data: see :class:`Run`."""
    return Run(run_dir)


class _GasReader:
    """The time folders of a run, read one whole time at a time (its fields
    are small; a few recent times are kept)."""

    def __init__(self, folders: tuple[Path, ...], nx: int, ny: int, rho_gas: float):
        self.folders, self.nx, self.ny, self.rho_gas = folders, nx, ny, rho_gas

    def present(self) -> set[str]:
        first = self.fields(0)
        return {name for name, values in first.items() if values is not None}

    @functools.lru_cache(maxsize=8)
    def fields(self, index: int) -> dict[str, np.ndarray | None]:
        cells = run_outputs.read_cells(self.folders[index], self.nx, self.ny)
        return {"eps_3D": cells.eps, "eps_2D": cells.eps2d, "U": cells.u, "p": self.rho_gas * cells.p,
                "Fp": cells.fp}


class _GasArray(BackendArray):
    """One variable over (time, y, x[, component]) for xarray's lazy indexing:
    only the times asked for are read."""

    def __init__(self, reader: _GasReader, name: str, shape: tuple[int, ...]):
        self.reader, self.name, self.shape, self.dtype = reader, name, shape, np.dtype(float)

    def __getitem__(self, key):
        return indexing.explicit_indexing_adapter(key, self.shape, indexing.IndexingSupport.BASIC, self._read)

    def _read(self, key: tuple) -> np.ndarray:
        chosen = np.arange(self.shape[0])[key[0]]
        stacked = np.stack([self.reader.fields(int(i))[self.name] for i in np.atleast_1d(chosen)]) \
            if np.size(chosen) else np.zeros((0,) + self.shape[1:])
        if np.ndim(chosen) == 0:
            return stacked[0][key[1:]]
        return stacked[(slice(None),) + tuple(key[1:])]
