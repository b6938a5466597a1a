"""Checkpoints of a coupled run (issue 9): the DEM half is LIGGGHTS's
restart file `dem/checkpoints/dem.STEP.restart`, written after the exchange
of DEM step STEP; the gas half is pcddFoam's time folder of the CFD step it
then solved, t = (STEP / interval + 1) cfd_dt (at the run's last step, where
no exchange happens, its final time). A checkpoint counts once its manifest
`checkpoints/ckpt-STEP.json` (every file's size and SHA-256, written beside
and renamed) is there and every file still matches it: a file cut short or
changed makes it ignored, and the one before is used.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

from .atomic_files import write_text

_RESTART = re.compile(r"dem\.(\d+)\.restart$")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _gas_folder(run_dir: Path, case, step: int) -> Path | None:
    """The time folder that goes with the DEM restart of `step`, if written."""
    exchanges = step // case.interval + (0 if step >= case.dem_steps else 1)
    time = exchanges * case.cfd_dt
    for folder in (Path(run_dir) / "cfd").iterdir():
        try:
            value = float(folder.name)
        except ValueError:
            continue
        if folder.is_dir() and abs(value - time) <= 1e-9 * max(time, case.cfd_dt):
            return folder
    return None


def restart_steps(run_dir: Path) -> list[int]:
    folder = Path(run_dir) / "dem" / "checkpoints"
    steps = [int(m.group(1)) for p in folder.glob("dem.*.restart") if (m := _RESTART.search(p.name))]
    return sorted(steps)


def write_manifests(run_dir: Path, case, *, settled_only: bool) -> list[Path]:
    """Manifests for the checkpoints both codes have finished writing: while
    the run goes (`settled_only`), every one but the newest (which LIGGGHTS
    or pcddFoam may still be writing); after it, all. Returns those written."""
    run_dir = Path(run_dir)
    steps = restart_steps(run_dir)
    if settled_only:
        steps = steps[:-1]
    written = []
    for step in steps:
        manifest = run_dir / "checkpoints" / f"ckpt-{step}.json"
        gas = _gas_folder(run_dir, case, step)
        if manifest.exists() or gas is None:
            continue
        files = [run_dir / "dem" / "checkpoints" / f"dem.{step}.restart"]
        files += sorted(p for p in gas.rglob("*") if p.is_file())
        body = {"dem_step": step, "cfd_time": gas.name,
                "files": {str(p.relative_to(run_dir)): {"bytes": p.stat().st_size, "sha256": _sha256(p)}
                          for p in files}}
        manifest.parent.mkdir(exist_ok=True)
        write_text(manifest, json.dumps(body, indent=1) + "\n")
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


def newest_complete(run_dir: Path) -> tuple[dict | None, list[str]]:
    """The newest checkpoint whose files all match its manifest (its
    manifest's content, or None) and, for every newer one, why it was
    passed over."""
    run_dir = Path(run_dir)
    manifests = sorted((run_dir / "checkpoints").glob("ckpt-*.json"),
                       key=lambda p: int(p.stem.split("-")[1]), reverse=True)
    passed_over = []
    for manifest in manifests:
        wrong = problems(run_dir, manifest)
        if not wrong:
            return json.loads(manifest.read_text()), passed_over
        passed_over.append(f"{manifest.name}: " + "; ".join(wrong))
    return None, passed_over
