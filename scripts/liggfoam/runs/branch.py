"""`liggfoam branch RUN_DIR --from T --out NEW --set KEY=VALUE`: a new run
that starts from a run's checkpoint at time T with some inputs changed (a
higher Hamaker constant from a developed state, another drag law, a longer
end time), as OpenFOAM users restart a case from a written time with an
edited dictionary.

NEW gets the parent's outputs up to the checkpoint (particle snapshots,
gas time folders, ParaView files, the series files cut to it, the logs as
they were) and its own inputs; the keys the checkpoint's state fixes
(case.CHECKPOINT_FIXED_KEYS: the mesh, the particles, the time steps, ...)
are refused, every one at once, before anything is written. NEW/branch.json
and its summary name the parent, the checkpoint and what changed. A branch
that changes nothing is the parent's run from the checkpoint on, to the
byte (from a periodic checkpoint).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

from ..base.atomic_files import write_text
from . import checkpoints, run_outputs
from ..inputs.case import CHECKPOINT_FIXED_KEYS, RunCase
from ..base.errors import CaseError
from .launch import execute
from .resume import set_aside_after, use_inputs
from .run_folder import RESUMES_FILE, clear_for_a_new_run, run_lock

BRANCH_FILE = "branch.json"
#: What a branch does not take from its parent: the parent's own records.
_NOT_COPIED = ("summary.json", RESUMES_FILE, BRANCH_FILE, "report.html", "post", ".lock", ".disk_reserve",
               "coupling.sock", "STOP")


def branch_problems(parent: RunCase, overrides: dict) -> list[str]:
    """The changed keys a checkpoint's state fixes, one line each."""
    return [f"{key}: fixed by the checkpoint ({why}), {getattr(parent, key)!r} in the parent; "
            "a run of another value starts from t = 0"
            for key, why in CHECKPOINT_FIXED_KEYS.items() if key in overrides and overrides[key] != getattr(parent, key)]


def checkpoint_at(run_dir: Path, case: RunCase, time: float) -> dict:
    """The complete checkpoint of the run at simulated time ``time`` (to half
    a DEM step); CaseError naming the times there are."""
    complete = []
    for manifest in sorted((run_dir / "checkpoints").glob("ckpt-*.json"), key=lambda p: int(p.stem.split("-")[1])):
        if not checkpoints.problems(run_dir, manifest):
            body = json.loads(manifest.read_text())
            if abs(body["dem_step"] * case.dem_dt - time) <= case.dem_dt / 2:
                return body
            complete.append(body["dem_step"] * case.dem_dt)
    there = ", ".join(f"{t:g}" for t in complete) or "none"
    raise CaseError(f"--from: {run_dir} has no complete checkpoint at t = {time:g} s (complete ones: {there} s)")


def _copy_up_to(parent: Path, child: Path, case: RunCase, step: int, gas_time: float) -> None:
    """The parent's folder without its own records and without the bulk of
    what came after the checkpoint (set_aside_after cuts the rest)."""
    later = gas_time * (1 + 1e-9)

    def ignore(folder: str, names: list[str]) -> set[str]:
        here = Path(folder)
        skip = {n for n in names if here == parent and (n in _NOT_COPIED or n.startswith(("superseded-", "incomplete")))}
        for name in names:
            stem = name.split(".")[0]
            if here.name == "dump" and name.startswith("particles_") and int(stem[10:] or 0) > step:
                skip.add(name)
            elif here.name == "checkpoints" and name.startswith("dem.") and name.endswith(".restart") \
                    and int(name.split(".")[1]) > step:
                skip.add(name)
            elif here == parent / "cfd" and _time_name(name) is not None and _time_name(name) > later:
                skip.add(name)
        return skip
    shutil.copytree(parent, child, ignore=ignore, symlinks=True)


def _time_name(name: str) -> float | None:
    try:
        return float(name)
    except ValueError:
        return None


def branch(run_dir: Path, time: float, out: Path, overrides: dict, *, force: bool = False, echo=print) -> dict:
    """Start NEW (``out``) from the checkpoint of ``run_dir`` at ``time`` with
    ``overrides``; returns NEW's summary."""
    parent_dir = Path(run_dir).resolve()
    parent = run_outputs.load_inputs(parent_dir)  # FileNotFoundError: not a run folder
    known = {f.name for f in dataclasses.fields(RunCase)}
    problems = [f"{key}: unknown key" for key in sorted(set(overrides) - known)]
    problems += branch_problems(parent, {k: v for k, v in overrides.items() if k in known})
    if problems:
        raise CaseError.listing("liggfoam branch", problems)
    child_case = RunCase(**{**dataclasses.asdict(parent), **overrides})
    child_case.validate()
    manifest = checkpoint_at(parent_dir, parent, time)
    if child_case.end_time <= manifest["dem_step"] * parent.dem_dt + parent.dem_dt / 2:
        raise CaseError(f"end_time: {child_case.end_time:g} s is not after the checkpoint at t = {time:g} s")
    child = Path(out).resolve()
    if child == parent_dir or parent_dir in child.parents:
        raise CaseError(f"--out: {child} is the parent's folder or inside it")
    clear_for_a_new_run(child, force)
    if child.exists():
        child.rmdir()  # empty: copytree makes it
    step, gas_time = manifest["dem_step"], float(manifest["cfd_time"])
    _copy_up_to(parent_dir, child, parent, step, gas_time)
    with run_lock(child):
        shutil.rmtree(set_aside_after(child, parent, step, gas_time))  # the parent's, after the checkpoint
        changed = {k: [getattr(parent, k), getattr(child_case, k)] for k in overrides
                   if getattr(parent, k) != getattr(child_case, k)}
        record = {"parent": str(parent_dir), "dem_step": step, "cfd_time": manifest["cfd_time"], "changed": changed}
        write_text(child / BRANCH_FILE, json.dumps(record, indent=1) + "\n", durable=True)
        write_text(child / RESUMES_FILE, json.dumps([{"dem_step": step, "cfd_time": manifest["cfd_time"],
                                                       "branched_from": str(parent_dir)}], indent=1) + "\n")
        use_inputs(child, child_case, manifest["cfd_time"])
        echo(f"branch {child} of {parent_dir} at t = {time:g} s (DEM step {step})"
             + (": " + ", ".join(f"{k} {a!r} -> {b!r}" for k, (a, b) in changed.items()) if changed else ""))
        return execute(child_case, child, resume_from=manifest, echo=echo, locked=True)
