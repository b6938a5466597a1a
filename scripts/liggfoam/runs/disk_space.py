"""What a run will write, and whether the disk has room for it.

The estimate is per kind of output, from sizes measured on the toolkit's
own runs (smoke case, 2026-12): a particle line of the LIGGGHTS text dump
~105 bytes and ~165 bytes of ParaView file; an OpenFOAM write ~570 bytes a
cell (ASCII fields and boundaries) plus ~180 bytes of ParaView file (with
dump_format "text"; the series file instead: 8 bytes a value); a row
of porosity probes ~380 bytes; pcddFoam's log ~1.1 kB a CFD step it
shows whole (the solver lines) and its table of gas steps ~160 bytes a
step (~300 in a periodic riser, with the drive's columns), LIGGGHTS's log
~160 bytes a thermo row. A run is refused before
it starts when the free space is below 1.2 x the estimate plus the reserve,
and stopped (both codes, cleanly, with a checkpoint) when the free space
falls below the reserve while it goes: the reserve and a held file (freed
then) keep room for the stop's checkpoint, the summary and the last
ParaView files.
"""

from __future__ import annotations

import shutil
from pathlib import Path

MB = 1 << 20


_PARTICLE_LINE, _PARTICLE_VTK = 105, 165
_CELL_WRITE, _CELL_VTK = 570, 180
#: the series file (dump_format "hdf5"): 8 bytes a value, 13 a particle
#: (the dump's 12 columns and z), 9 a cell (eps, eps2D, p, U, Fp)
_PARTICLE_HDF5, _CELL_HDF5 = 13 * 8, 9 * 8
_PROBE_ROW, _CFD_LOG_STEP, _THERMO_ROW = 380, 1100, 160
_GAS_STEP_ROW, _DRIVE_COLUMNS = 160, 140
_MESH_AND_INPUTS = 256 * 1024
_RESTART_PARTICLE, _CHECKPOINT_CELL = 520, 260  # a checkpoint: LIGGGHTS restart file + full-precision time folder


def checkpoint_bytes(case) -> int:
    """One checkpoint: the DEM restart file and the gas time folder."""
    particles = max(case.n_particles, case.feed_target if case.feed_mode == "rate" else 0)
    return particles * _RESTART_PARTICLE + case.nx * case.ny * _CHECKPOINT_CELL + 64 * 1024


def held_bytes(case) -> int:
    """The reserve file held while a case runs: room for a stop's checkpoint."""
    return max(4 * MB, 2 * checkpoint_bytes(case))


def expected_output(case) -> dict[str, int]:
    """Bytes a run of `case` writes, by kind, and their total."""
    cfd_steps = case.dem_steps // case.interval
    particles = max(case.n_particles, case.feed_target if case.feed_mode == "rate" else 0)
    dumps = case.dem_steps // case.dump_every + 1 if case.dump_every else 0
    writes = cfd_steps // case.cfd_write_every + 1
    text = case.dump_format == "text"
    parts = {
        "particle snapshots": dumps * particles * (_PARTICLE_LINE + _PARTICLE_VTK if text else _PARTICLE_HDF5),
        "gas fields": writes * case.nx * case.ny * (_CELL_WRITE + (_CELL_VTK if text else _CELL_HDF5)),
        "porosity probes": (cfd_steps // case.probe_every) * _PROBE_ROW if case.probe_every else 0,
        "logs": (1 + cfd_steps // (case.gas_log_every or case.cfd_write_every)) * _CFD_LOG_STEP
                + cfd_steps * (_GAS_STEP_ROW + (_DRIVE_COLUMNS if case.riser == "periodic" else 0))
                + (case.dem_steps // case.thermo_every + 1) * _THERMO_ROW,
        "mesh and inputs": _MESH_AND_INPUTS,
        "checkpoints": (cfd_steps // case.checkpoint_exchanges + 1 if case.checkpoint_exchanges else 1)
                       * checkpoint_bytes(case),
    }
    parts["total"] = sum(parts.values())
    return parts


def reserve_bytes(case) -> int:
    """Free space a running case keeps: 8 MB plus 1 % of its output."""
    return 8 * MB + expected_output(case)["total"] // 100


def free_bytes(path: Path) -> int:
    """Free bytes on the file system of `path` (or of its nearest existing parent)."""
    path = Path(path).resolve()
    while not path.exists():
        path = path.parent
    return shutil.disk_usage(path).free


def describe(parts: dict[str, int]) -> str:
    return ", ".join(f"{k} {v / MB:.1f} MB" for k, v in parts.items() if k != "total")


def room_problem(case, run_dir: Path) -> str:
    """'' if the disk of `run_dir` has room for the run, else why not."""
    parts = expected_output(case)
    need = int(1.2 * parts["total"]) + reserve_bytes(case)
    free = free_bytes(run_dir)
    if free >= need:
        return ""
    return (f"not enough free space for {run_dir}: the run writes about {parts['total'] / MB:.1f} MB "
            f"({describe(parts)}); with a 20 % margin and the {reserve_bytes(case) / MB:.1f} MB reserve it needs "
            f"{need / MB:.1f} MB, {free / MB:.1f} MB are free (fewer outputs: dump_every, cfd_write_every, "
            "probe_every)")


class DiskReserve:
    """A file that holds disk space for the end of a run; release() frees it."""

    def __init__(self, path: Path, size: int):
        self.path = Path(path)
        try:
            with open(self.path, "wb") as f:
                f.write(b"\0" * size)  # written, not sparse: the space is taken
        except OSError:
            self.path.unlink(missing_ok=True)

    def release(self) -> None:
        self.path.unlink(missing_ok=True)
