"""Reading a run's series file, RUN_DIR/series.h5 (its layout and writer:
time_series.py): which snapshots and gas times it holds, and one snapshot's
columns. Opened in HDF5's SWMR read mode, so that a file the launcher is
appending to, or left by a launcher that was killed, reads as what it had
stored."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

SERIES_FILE = "series.h5"
XDMF_FILE = "series.xdmf"
#: /particles' index arrays, one row per snapshot (dtype, unit, meaning);
#: every other array of /particles is a column, but z (the slab's
#: mid-plane, for ParaView).
INDEX_ARRAYS = {"step": ("i8", "-", "the snapshot's DEM step"), "time": ("f8", "s", "the snapshot's time"),
                "start": ("i8", "-", "the snapshot's first row"),
                "count": ("i8", "-", "the snapshot's number of rows")}
_NOT_A_DUMP_COLUMN = set(INDEX_ARRAYS) | {"z"}


def series_path(run_dir: Path) -> Path:
    return Path(run_dir) / SERIES_FILE


def open_to_read(path: Path) -> h5py.File:
    return h5py.File(path, "r", swmr=True)


@dataclass(frozen=True)
class StoredSnapshot:
    """One particle snapshot in a series file: run_outputs.read_particles reads
    it as it reads a text dump."""
    path: Path
    step: int
    start: int
    count: int

    def columns(self) -> dict[str, np.ndarray]:
        """The dump's columns (the readers' names), rows in id order."""
        with open_to_read(self.path) as f:
            group = f["particles"]
            rows = slice(self.start, self.start + self.count)
            return {name: group[name][rows] for name in group if name not in _NOT_A_DUMP_COLUMN}


def stored_snapshots(run_dir: Path) -> list[tuple[int, StoredSnapshot]]:
    """(DEM step, snapshot) of every snapshot in RUN_DIR/series.h5, in step order."""
    path = series_path(run_dir)
    if not path.is_file():
        return []
    with open_to_read(path) as f:
        group = f["particles"]
        steps, starts, counts = (group[name][:] for name in ("step", "start", "count"))
    return sorted((int(s), StoredSnapshot(path, int(s), int(a), int(n))) for s, a, n in zip(steps, starts, counts))


def stored_gas_times(run_dir: Path) -> np.ndarray:
    """The gas times [s] RUN_DIR/series.h5 holds (t = 0 first)."""
    path = series_path(run_dir)
    if not path.is_file():
        return np.zeros(0)
    with open_to_read(path) as f:
        return f["gas/time"][:]
