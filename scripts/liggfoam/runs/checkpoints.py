"""Checkpoints of a coupled run: the DEM half is LIGGGHTS's
restart file `dem/checkpoints/dem.STEP.restart`, written between runs at a
periodic checkpoint (before the exchange of STEP) or at a clean stop (one
step after an exchange); the gas half is pcddFoam's time folder of the time
it had solved to then, t = ceil(STEP / interval) cfd_dt (the same time at a
periodic checkpoint). A checkpoint counts once its manifest
`checkpoints/ckpt-STEP.json` (every file's size and SHA-256, written beside
and renamed) is there and every file still matches it: a file cut short or
changed makes it ignored, and the one before is used.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

from ..base.atomic_files import write_text
from ..base.foam_io import GAS_STEPS, time_folders

_RESTART = re.compile(r"dem\.(\d+)\.restart$")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def gas_step(case, dem_step: int) -> int:
    """The CFD step whose time folder goes with a DEM restart file of
    `dem_step`: the restart is written before the exchange of its step (a
    periodic one, between runs) or between exchanges (a stop), when the gas
    has been solved up to the next exchange's time."""
    return -(-dem_step // case.interval)


def _gas_folders(run_dir: Path, case, step: int) -> list[Path]:
    """The time folder(s) that go with the DEM restart of `step` ([] until
    written; one per rank for a decomposed case)."""
    time = gas_step(case, step) * case.cfd_dt
    found = [folder for value, folder in time_folders(Path(run_dir) / "cfd", decomposed=True)
             if abs(value - time) <= 1e-9 * max(time, case.cfd_dt)]
    return found if len(found) == (case.cfd_ranks if case.cfd_ranks > 1 else 1) else []


def restart_steps(run_dir: Path) -> list[int]:
    folder = Path(run_dir) / "dem" / "checkpoints"
    steps = [int(m.group(1)) for p in folder.glob("dem.*.restart") if (m := _RESTART.search(p.name))]
    return sorted(steps)


def _tail(path: Path, size: int = 1 << 16) -> str:
    try:
        with open(path, "rb") as f:
            f.seek(max(0, f.seek(0, 2) - size))
            return f.read().decode(errors="replace")
    except OSError:
        return ""


def _both_codes_went_past(run_dir: Path, case, step: int) -> bool:
    """Both codes' logs show they went on after the checkpoint of `step`:
    LIGGGHTS printed a later thermo row (it writes the restart file before
    that step's output ends), pcddFoam finished a later time step (it writes
    the time folder before it waits for the next exchange; its table of gas
    steps has a row for every step, its log a block for some)."""
    rows = re.findall(r"^\s*(\d+)\s+\S+\s+\d+\s", _tail(Path(run_dir) / "dem" / "log.liggghts"), re.MULTILINE)
    table = Path(run_dir) / "cfd" / GAS_STEPS
    if table.is_file():
        times = re.findall(r"^([-+0-9.eE]+),", _tail(table), re.MULTILINE)
    else:
        times = re.findall(r"^Time = (\S+)$", _tail(Path(run_dir) / "cfd" / "log.pcddFoam"), re.MULTILINE)
    gas_time = gas_step(case, step) * case.cfd_dt
    try:
        return bool(rows and times) and int(rows[-1]) > step and float(times[-1]) > gas_time * (1 + 1e-9)
    except ValueError:
        return False


def write_manifests(run_dir: Path, case, *, settled_only: bool, ended: bool = False) -> list[Path]:
    """Manifests for the checkpoints both codes have finished writing: while
    the run goes (`settled_only`), every one but the newest (which LIGGGHTS
    or pcddFoam may still be writing); after a run both codes ended well,
    all; after one they did not (`ended`, e.g. killed), the newest too if
    both logs show they went past it. Returns those written."""
    run_dir = Path(run_dir)
    steps = restart_steps(run_dir)
    if settled_only and steps and not (ended and _both_codes_went_past(run_dir, case, steps[-1])):
        steps = steps[:-1]
    written = []
    for step in steps:
        manifest = run_dir / "checkpoints" / f"ckpt-{step}.json"
        gas = _gas_folders(run_dir, case, step)
        if manifest.exists() or not gas:
            continue
        files = [run_dir / "dem" / "checkpoints" / f"dem.{step}.restart"]
        files += sorted(p for folder in gas for p in folder.rglob("*") if p.is_file())
        body = {"dem_step": step, "cfd_time": gas[0].name,
                "files": {str(p.relative_to(run_dir)): {"bytes": p.stat().st_size, "sha256": _sha256(p)}
                          for p in files}}
        manifest.parent.mkdir(exist_ok=True)
        write_text(manifest, json.dumps(body, indent=1) + "\n", durable=True)
        written.append(manifest)
    return written


def problems(run_dir: Path, manifest: Path) -> list[str]:
    """What no longer matches a checkpoint's manifest ([] if it is complete)."""
    run_dir = Path(run_dir)
    try:
        body = json.loads(Path(manifest).read_text())
    except (OSError, ValueError) as e:
        return [f"{manifest.name}: unreadable ({e})"]
    out = []
    for rel, want in body.get("files", {}).items():
        path = run_dir / rel
        if not path.is_file():
            out.append(f"{rel}: missing")
        elif path.stat().st_size != want["bytes"]:
            out.append(f"{rel}: {path.stat().st_size} bytes, the manifest says {want['bytes']}")
        elif _sha256(path) != want["sha256"]:
            out.append(f"{rel}: its checksum differs from the manifest's")
    return out


def newest_complete(run_dir: Path, steps: set[int] | None = None) -> tuple[dict | None, list[str]]:
    """The newest checkpoint whose files all match its manifest (its
    manifest's content, or None) and, for every newer one, why it was
    passed over. `steps`: only checkpoints of these DEM steps (the periodic
    ones: a run continued from one is the uninterrupted run bit for bit)."""
    run_dir = Path(run_dir)
    manifests = sorted((run_dir / "checkpoints").glob("ckpt-*.json"),
                       key=lambda p: int(p.stem.split("-")[1]), reverse=True)
    passed_over = []
    for manifest in manifests:
        if steps is not None and int(manifest.stem.split("-")[1]) not in steps:
            passed_over.append(f"{manifest.name}: a clean stop's, between the periodic checkpoints "
                               "(continued from a periodic one, the run is the uninterrupted run exactly)")
            continue
        wrong = problems(run_dir, manifest)
        if not wrong:
            return json.loads(manifest.read_text()), passed_over
        passed_over.append(f"{manifest.name}: " + "; ".join(wrong))
    return None, passed_over
