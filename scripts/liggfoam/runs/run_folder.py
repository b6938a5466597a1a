"""A run folder's life outside the run itself: making it, telling what it
holds (new, complete, incomplete, of other inputs), setting it aside, the
lock a launcher holds in it, and the record of its resumes.

Run folder: inputs.json (the inputs as run), dem/ (in.liggghts,
log.liggghts, outlet_flux.csv, outlet_removed.csv, dump/particles_STEP.txt,
checkpoints/), cfd/ (the OpenFOAM case, log.pcddFoam,
postProcessing/porosityProbes.csv), checkpoints/ (one manifest per
checkpoint), vtk/ (ParaView files, converted while the run goes),
summary.json, resumes.json.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
from dataclasses import asdict
from pathlib import Path

from ..base.atomic_files import write_text
from . import disk_space
from . import run_outputs
from ..inputs.case import LOG_ONLY_KEYS, STATISTICS_KEYS, RunCase
from ..base.errors import CaseError, DiskSpaceError
from ..inputs.foam_case import decompose_case, gas_case_of, mesh_case, write_case
from ..base.mpi import require_launcher


def prepare_run(case: RunCase, run_dir: Path, *, force: bool = False) -> Path:
    """Create the run folder: inputs, OpenFOAM case (meshed), LIGGGHTS input."""
    case.validate()
    require_launcher(case.mpi_launcher)
    run_dir = Path(run_dir).resolve()
    clear_for_a_new_run(run_dir, force)
    problem = _write_problem(run_dir)
    if problem:
        raise CaseError(problem)
    problem = disk_space.room_problem(case, run_dir)
    if problem:
        raise DiskSpaceError(problem)
    made = _first_missing(run_dir)
    try:
        (run_dir / "dem" / "dump").mkdir(parents=True)
        (run_dir / "dem" / "checkpoints").mkdir()
        write_inputs(run_dir, case)
        write_case(run_dir / "cfd", gas_case_of(case))
        mesh_case(run_dir / "cfd")
        if case.cfd_ranks > 1:
            decompose_case(run_dir / "cfd")
    except BaseException:
        # Half a run folder holds nothing of value and would block the rerun.
        shutil.rmtree(made if made else run_dir, ignore_errors=True)
        if not made:
            run_dir.mkdir(exist_ok=True)  # it was there, empty, before
        raise
    return run_dir


def clear_for_a_new_run(run_dir: Path, force: bool) -> None:
    """A folder that holds a run is kept (FileExistsError) unless ``force``,
    then removed once no launcher runs in it (RunBusy otherwise)."""
    if run_dir.exists() and any(run_dir.iterdir()):
        if not force:
            raise FileExistsError(f"{run_dir} already holds a run and is kept (--force replaces it)")
        ensure_idle(run_dir)
        shutil.rmtree(run_dir)


def write_inputs(run_dir: Path, case: RunCase) -> Path:
    """RUN_DIR/inputs.json: the inputs the run is made with (RunCase's fields),
    flushed to the disk (a resume and a branch read them back)."""
    return write_text(Path(run_dir) / "inputs.json", json.dumps(asdict(case), indent=1) + "\n", durable=True)


def _first_missing(path: Path) -> Path | None:
    """The outermost folder of `path` that does not exist yet (None: it does)."""
    missing = None
    while not path.exists():
        missing, path = path, path.parent
    return missing


def _write_problem(run_dir: Path) -> str:
    """Why the run folder cannot be made or written there ('' if it can)."""
    existing = run_dir
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        return f"{run_dir}: {existing} is a file, not a folder"
    if os.statvfs(existing).f_flag & os.ST_RDONLY:
        return f"{run_dir}: {existing} is on a read-only file system"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"{run_dir}: no permission to write in {existing}"
    return ""


def run_state(case: RunCase, run_dir: Path) -> str:
    """'new' (no run there), 'complete' (a finished run of these inputs),
    'incomplete' (a run of these inputs that failed or was cut short), or
    'different' (a run of other inputs)."""
    run_dir = Path(run_dir)
    if not run_dir.exists() or not any(run_dir.iterdir()):
        return "new"
    try:
        inputs = run_outputs.stored_inputs(run_dir)
    except (OSError, ValueError, TypeError):
        return "different"
    wanted = json.loads(json.dumps(asdict(case)))
    # the statistics' definitions are not the run's (post gives others), nor
    # is how much it logs
    if any(inputs.get(k) != v for k, v in wanted.items() if k not in STATISTICS_KEYS + LOG_ONLY_KEYS):
        return "different"
    try:
        status = json.loads((run_dir / "summary.json").read_text()).get("status")
    except (OSError, ValueError):
        status = None
    return "complete" if status == "complete" else "incomplete"


def set_aside(run_dir: Path, label: str = "incomplete") -> Path:
    """Rename a run folder to NAME.LABEL-K (kept, never deleted)."""
    run_dir = Path(run_dir)
    k = 1
    while (target := run_dir.with_name(f"{run_dir.name}.{label}-{k}")).exists():
        k += 1
    run_dir.rename(target)
    return target


class RunBusy(CaseError):
    """Another launcher is running in this run folder (the folder the user
    named: exit status 2)."""


@contextlib.contextmanager
def run_lock(run_dir: Path):
    """Held while a launcher runs in `run_dir` (released by the kernel if it dies)."""
    with open(Path(run_dir) / ".lock", "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunBusy(f"{run_dir}: another liggfoam run is going on in it") from None
        yield


def busy(run_dir: Path) -> bool:
    """A launcher is running in `run_dir` (looked at without writing there)."""
    try:
        with open(Path(run_dir) / ".lock") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except FileNotFoundError:
        return False
    except BlockingIOError:
        return True
    return False


def ensure_idle(run_dir: Path) -> None:
    """RunBusy if a launcher is running in `run_dir` (nothing may move it)."""
    if (Path(run_dir) / ".lock").exists():
        with run_lock(run_dir):
            pass


RESUMES_FILE = "resumes.json"  # every resume of a run folder, oldest first (see resume.py)


def resume_history(run_dir: Path) -> list[dict]:
    """Every resume of this run folder so far, oldest first (written when
    each began, so that a resumed run killed in turn still counts)."""
    try:
        return json.loads((Path(run_dir) / RESUMES_FILE).read_text())
    except (OSError, ValueError):
        return []


