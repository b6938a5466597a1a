"""Reading a run folder's outputs: the inputs as run, particle snapshots,
cell fields, the outlet flux series and the porosity probes.

Layout (written by ``liggfoam run``):

    inputs.json                       every case input (RunCase fields)
    summary.json                      status, timings, final counts
    series.h5, series.xdmf            particle snapshots and gas writes (time_series.py)
    dem/dump/particles_STEP.txt       LIGGGHTS snapshots: id x y vx vy radius eps_i drag_x drag_y ...
                                      (dump_format "hdf5": until stored in series.h5)
    dem/outlet_flux.csv               G_s per window (fix riser/feed)
    cfd/<time>/eps, U, p              pcddFoam's cell fields (cell i + nx j)
    cfd/postProcessing/porosityProbes.csv   eps_3D in bins across the riser at H

Everything here works on a run that is still going or was cut short: it
reads what is there (a snapshot is complete once a later one exists or the
run has ended; see :func:`complete_snapshots`).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..base import foam_io
from . import series_file
from ..inputs.case import RunCase

PARTICLE_COLUMNS = ("id", "x", "y", "vx", "vy", "radius", "eps", "drag_x", "drag_y")
#: Columns of snapshots made since the solids' force budget (older ones lack them).
BUDGET_COLUMNS = ("force_y", "gas_force_y", "cell_eps")
#: ... and of a short-lived earlier layout, with the gas's dp/dy at the particle
#: (after an exchange at the step: the next interval's) in place of its force.
BUDGET_COLUMNS_WITH_GRADIENT = ("force_y", "gradp_y", "cell_eps")
#: The readers' names of the dump's LIGGGHTS columns (dem_input.DUMP_COLUMNS;
#: f_drag[8] and [10] of earlier layouts), the others as LIGGGHTS names them.
DUMP_NAMES = {"f_drag[1]": "eps", "f_drag[2]": "drag_x", "f_drag[3]": "drag_y", "fy": "force_y",
              "f_drag[18]": "gas_force_y", "f_drag[23]": "cell_eps", "f_drag[8]": "cell_eps", "f_drag[10]": "gradp_y"}
#: Unit and meaning of every column a snapshot has, by the readers' names.
PARTICLE_UNITS = {
    "id": ("-", "the particle's LIGGGHTS id"), "x": ("m", "centre, across the riser"),
    "y": ("m", "centre, height"), "vx": ("m/s", "velocity across"), "vy": ("m/s", "velocity up"),
    "radius": ("m", "the particle's radius"), "eps": ("-", "the PCDD porosity the drag law saw (eps_i)"),
    "drag_x": ("N", "the gas's drag on the particle, across"), "drag_y": ("N", "the gas's drag on the particle, up"),
    "force_y": ("N", "the whole force on the particle, up (drag, pressure, gravity, contacts, walls, vdW)"),
    "gas_force_y": ("N", "the gas's force on the particle, up (drag - V_p dp/dy)"),
    "cell_eps": ("-", "the gas porosity at the particle those forces were prepared with"),
    "gradp_y": ("Pa/m", "the gas's dp/dy at the particle (an earlier layout)"),
}


# Inputs added after a run could have been made, with the value that
# reproduces how such a run ran (not today's default): a resumed run keeps
# the inputs it was made with, and a comparison shows the difference.
BEFORE_THE_INPUT = {
    "pressure_solver": "PCG",  # before the direct solver: PCG to the case's tolerance
    "outlet_wait": 0,          # before the outlet's wait: removed at the step after the crossing
    "dump_format": "text",     # before the series file: text snapshots and VTK files
    "gas_log_every": 1,        # before the table of gas steps: the gas's whole log block every step
}


def stored_inputs(run_dir: Path) -> dict:
    """A run's inputs.json, with the inputs added since it was made at the
    value that reproduces how it ran (BEFORE_THE_INPUT) or, for the others,
    their defaults (new options whose default is the old behaviour)."""
    path = Path(run_dir) / "inputs.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a liggfoam run folder (no inputs.json)")
    values = json.loads(path.read_text())
    for key, value in BEFORE_THE_INPUT.items():
        values.setdefault(key, value)
    defaults = json.loads(json.dumps(dataclasses.asdict(RunCase())))
    # through RunCase: an older name of a drag choice becomes its parts
    return json.loads(json.dumps(dataclasses.asdict(RunCase(**{**defaults, **values}))))


def load_inputs(run_dir: Path) -> RunCase:
    """The RunCase a run was made from (its inputs.json)."""
    return RunCase(**stored_inputs(run_dir))


def read_columns(path: Path) -> dict[str, np.ndarray]:
    """A CSV table of numbers with a header row (post/*.csv) as its columns."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = np.array(body, dtype=float).reshape(-1, len(header))
    return {h: data[:, i] for i, h in enumerate(header)}


def load_summary(run_dir: Path) -> dict | None:
    path = Path(run_dir) / "summary.json"
    return json.loads(path.read_text()) if path.is_file() else None


def launch_summary_paths(run_dir: Path) -> list[Path]:
    """summary.json of a run and of every leg a resume set aside (superseded-K/)."""
    run_dir = Path(run_dir)
    return [run_dir / "summary.json"] + sorted(run_dir.glob("superseded-*/summary.json"))


def wall_time(run_dir: Path) -> float | None:
    """Wall seconds of every leg of a run: its summary's and those of the
    legs a resume set aside (superseded-K/summary.json; a leg killed before
    it wrote one does not count)."""
    walls = []
    for path in launch_summary_paths(run_dir):
        try:
            walls.append(float(json.loads(path.read_text())["timings_s"]["wall"]))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return sum(walls) if walls else None


def run_finished(run_dir: Path) -> bool:
    """True once the launcher has written summary.json (complete or failed)."""
    return (Path(run_dir) / "summary.json").is_file()


# --- particles ---------------------------------------------------------------

_SNAPSHOT = re.compile(r"particles_(\d+)\.txt$")


def snapshot_files(run_dir: Path) -> list[tuple[int, Path]]:
    """(DEM step, file) of every particle snapshot, in step order."""
    folder = Path(run_dir) / "dem" / "dump"
    found = []
    if folder.is_dir():
        for path in folder.iterdir():
            match = _SNAPSHOT.search(path.name)
            if match:
                found.append((int(match.group(1)), path))
    return sorted(found)


def complete_snapshots(run_dir: Path) -> list[tuple[int, Path]]:
    """Snapshots that are fully written, in step order: those in the series
    file (series_file.StoredSnapshot) and the text ones not yet in it, all
    but the newest text one while the run goes. read_particles reads either."""
    stored = series_file.stored_snapshots(run_dir)
    steps = {step for step, _ in stored}
    files = snapshot_files(run_dir)
    files = files if run_finished(run_dir) else files[:-1]
    return sorted(stored + [(step, path) for step, path in files if step not in steps], key=lambda item: item[0])


@dataclass
class Particles:
    step: int
    time: float
    columns: dict[str, np.ndarray]  # PARTICLE_COLUMNS, rows sorted by id

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["id"])


def read_particles(path, dem_dt: float) -> Particles:
    """One snapshot of complete_snapshots: a LIGGGHTS 'dump custom' file, or
    one stored in the run's series file."""
    if isinstance(path, series_file.StoredSnapshot):
        return Particles(path.step, path.step * dem_dt, path.columns())
    lines = Path(path).read_text().splitlines()
    step = int(lines[lines.index("ITEM: TIMESTEP") + 1])
    head = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    names = lines[head].split()[2:]
    count = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
    rows = np.loadtxt(lines[head + 1:head + 1 + count], ndmin=2) if count else np.zeros((0, len(names)))
    if rows.shape[0] != count:
        raise ValueError(f"{path}: {rows.shape[0]} particle rows, header says {count}")
    rows = rows[np.argsort(rows[:, 0], kind="stable")] if count else rows
    wanted = dict(zip(names, rows.T))
    columns = {DUMP_NAMES.get(k, k): v for k, v in wanted.items()}
    columns["id"] = columns["id"].astype(np.int64)
    return Particles(step, step * dem_dt, columns)


# --- cell fields ---------------------------------------------------------------

@dataclass
class CellFields:
    time: float
    eps: np.ndarray   # (ny, nx), row j = height: the 3D porosity
    u: np.ndarray     # (ny, nx, 3), interstitial gas velocity [m/s]
    p: np.ndarray     # (ny, nx), kinematic pressure p/rho [m2/s2]
    eps2d: np.ndarray | None = None  # (ny, nx), the particles' 2D area porosity
    fp: np.ndarray | None = None     # (ny, nx, 3), the particles' drag per unit volume [N/m3]


def field_times(run_dir: Path) -> list[tuple[float, Path]]:
    """(time, folder) of every written gas time with an eps field (t > 0)."""
    return [(t, p) for t, p in foam_io.time_folders(Path(run_dir) / "cfd") if t > 0 and (p / "eps").is_file()]


def complete_field_times(run_dir: Path) -> list[tuple[float, Path]]:
    times = field_times(run_dir)
    return times if run_finished(run_dir) else times[:-1]


def particle_cells(particles: Particles, nx: int, ny: int, width: float, height: float):
    """The gas cell (row j, column i) of each particle of a snapshot, on the
    riser's nx x ny grid (a particle on the top or side edge in the last)."""
    i = np.clip((particles["x"] / (width / nx)).astype(int), 0, nx - 1)
    j = np.clip((particles["y"] / (height / ny)).astype(int), 0, ny - 1)
    return j, i


def read_cells(folder: Path, nx: int, ny: int) -> CellFields:
    """A time folder's eps, U and p on the nx x ny grid. blockMesh numbers the
    cells of the riser's single block i + nx j (x fastest)."""
    folder = Path(folder)
    eps = foam_io.read_internal_field(folder / "eps")
    u = foam_io.read_internal_field(folder / "U")
    p = foam_io.read_internal_field(folder / "p")
    n = nx * ny

    def grid(values, width=1):
        shape = (ny, nx) if width == 1 else (ny, nx, width)
        if values.size == width:  # 'uniform' value
            return np.broadcast_to(np.asarray(values, float).reshape(-1), (n, width)).reshape(shape).copy()
        return np.asarray(values, float).reshape(shape)

    optional = {}
    for name, width in (("eps2D", 1), ("Fp", 3)):
        if (folder / name).is_file():
            optional[name.lower()] = grid(foam_io.read_internal_field(folder / name), width)
    return CellFields(float(folder.name), grid(eps), grid(u, 3), grid(p), **optional)


# --- series ------------------------------------------------------------------

#: The thermo columns of a run's LIGGGHTS log (dem_input.py writes them),
#: by their header names.
THERMO_NAMES = {"Step": "step", "Time": "time", "Atoms": "particles", "feed[1]": "removed", "feed[2]": "fed",
                "feed[4]": "feed_top", "feed[5]": "last_G_s", "vym": "mean_vy", "drag": "lambda", "drag[4]": "virtual",
                "couple[1": "exchanges", "couple[2": "wait_s", "couple[3": "pack_s", "CPU": "cpu_s",
                "wallf[1]": "wall_fy_left", "wallf[2]": "wall_fy_right", "wallf[3]": "wall_fy_bottom"}


def thermo_table(log_text: str) -> dict[str, np.ndarray]:
    """Every thermo row of a run's LIGGGHTS log as columns named by THERMO_NAMES
    (warnings between rows are skipped). Several runs in one log (a resumed
    run appends to it): the rows of the last header's columns, a later run's
    rows replacing those of the same and later steps."""
    names, rows = None, []
    for line in log_text.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            header = [THERMO_NAMES.get(w, w) for w in words]
            if header != names:
                names, rows = header, []
            continue
        if names and len(words) == len(names) and words[0].isdigit():
            try:
                row = [float(w) for w in words]
            except ValueError:
                continue
            while rows and rows[-1][0] >= row[0]:
                rows.pop()
            rows.append(row)
    if not names:
        return {}
    data = np.array(rows, float).reshape(-1, len(names))
    return {name: data[:, i] for i, name in enumerate(names)}


def inventory_series(run_dir: Path) -> dict[str, np.ndarray]:
    """Particles in the riser, removed, fed, the highest place a particle was
    fed at [m] and the virtual (mirror) particles of the PCDD sums over time
    (the thermo rows; a log without a column: NaN)."""
    log = Path(run_dir) / "dem" / "log.liggghts"
    table = thermo_table(log.read_text(errors="replace")) if log.is_file() else {}
    keys = ("time", "particles", "removed", "fed", "feed_top", "virtual")
    n = len(table.get("time", ()))
    return {k: table.get(k, np.full(n, np.nan)) for k in keys}

def flux_series(run_dir: Path) -> dict[str, np.ndarray]:
    """The outlet flux windows: start, end [s], mass [kg], particles, G_s [kg/m2s]."""
    path = Path(run_dir) / "dem" / "outlet_flux.csv"
    names = ("window_start", "window_end", "mass_removed", "particles_removed", "G_s")
    if not path.is_file():
        return {k: np.zeros(0) for k in names}
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    if rows and rows[0][0] == "window_start":
        rows = rows[1:]
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {k: data[:, i] for i, k in enumerate(names)}


def removal_series(run_dir: Path) -> dict[str, np.ndarray]:
    """Every particle that left (dem/outlet_removed.csv): step, time [s], id,
    mass [kg], x, y [m], vx, vy [m/s] and, from runs that record it, cell_eps
    (the gas porosity at the particle); empty columns without the file."""
    path = Path(run_dir) / "dem" / "outlet_removed.csv"
    if not path.is_file():
        return {k: np.zeros(0) for k in ("step", "time", "id", "mass", "x", "y", "vx", "vy")}
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r]
    header, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]  # a half-written last row is skipped
    data = np.array(body, dtype=float).reshape(-1, len(header))
    return {h: data[:, i] for i, h in enumerate(header)}


def probe_series(run_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, bin-centre r, eps[time, bin]) of the porosity probes at H."""
    path = Path(run_dir) / "cfd" / "postProcessing" / "porosityProbes.csv"
    if not path.is_file():
        return np.zeros(0), np.zeros(0), np.zeros((0, 0))
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = lines[0].strip().split(",")
    r = np.array([float(h.split("=")[1]) for h in header[1:]])
    body = [line for line in lines[1:] if line.count(",") == len(r)]  # a half-written last row is skipped
    data = np.loadtxt(body, delimiter=",", ndmin=2) if body else np.zeros((0, len(r) + 1))
    return data[:, 0], r, data[:, 1:]
