"""`liggfoam run --resume RUN_DIR`: continue a run that was stopped, killed
or failed from its newest complete checkpoint; and `run_if_needed`
(`liggfoam run --if-needed`), which skips a complete run, resumes an
unfinished one, or sets a folder aside and runs anew.

What the stopped run wrote after the checkpoint is moved, not deleted, into
RUN_DIR/superseded-K/ (same layout): particle snapshots and ParaView files
of the checkpoint's step and later (the continued run writes them again),
gas time folders after the checkpoint's time, restart files and manifests
after it, summary.json, and a copy of each log, series file and probe file
as it was. The live series files are cut to the rows the checkpoint holds:
outlet_flux.csv to the windows ended by its time, outlet_removed.csv to
its step, the porosity probes to the gas steps it solved; the continued
codes append to them (and to both logs). Each resume is recorded in
RUN_DIR/resumes.json when it begins (summary.json's `resumed`).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import re
import shutil
from pathlib import Path

from ..base import foam_io
from ..base.atomic_files import write_text
from . import checkpoints, run_outputs, time_series
from ..inputs.case import RunCase
from ..base.errors import CaseError
from ..inputs.foam_case import gas_case_of, renew_dictionaries
from .launch import execute, run
from .run_folder import RESUMES_FILE, ensure_idle, resume_history, run_lock, run_state, set_aside, write_inputs


class ResumeError(CaseError):
    """The run folder cannot be continued (the message says why): the
    user's input, exit status 2."""


def resume(run_dir: Path, *, echo=print, exact: bool = False, end_time: float | None = None) -> dict:
    """Continue the run in `run_dir` from its newest complete checkpoint
    (exact: its newest periodic one, so that the continued run is the
    uninterrupted run bit for bit); returns the new summary. With
    `end_time` later than the run's, a complete (or stopped) run goes on to
    it: the same bytes as a run made to `end_time` at once when its end was
    one of that run's periodic checkpoints."""
    run_dir = Path(run_dir).resolve()
    case = run_outputs.load_inputs(run_dir)
    case.validate()
    summary = run_outputs.load_summary(run_dir) or {}
    extended = None
    if end_time is not None:
        extended = extended_case(case, end_time)
        if not case.checkpoint_exchanges:
            raise CaseError(f"{run_dir}: the run writes no checkpoints (checkpoint_every = 0): it cannot be extended")
    elif summary.get("status") == "complete":
        raise ResumeError(f"{run_dir}: the run is complete, nothing to resume (--end-time T runs it further)")
    with run_lock(run_dir):  # held from the first file moved: no other launcher meanwhile
        checkpoints.write_manifests(run_dir, case, settled_only=True, ended=True)  # those a kill left without one
        newest, passed_over = checkpoints.newest_complete(run_dir, _periodic(case) if exact else None)
        if newest is None:
            hint = ("the case writes none (checkpoint_every = 0)" if not case.checkpoint_exchanges
                    else "none was complete" + (": " + "; ".join(passed_over) if passed_over else ""))
            raise ResumeError(f"{run_dir}: no checkpoint to resume from ({hint})")
        for why in passed_over:
            echo(f"checkpoint passed over: {why}")
        superseded = set_aside_after(run_dir, case, newest["dem_step"], float(newest["cfd_time"]))
        echo(f"outputs after the checkpoint moved to {superseded}")
        if extended is None:
            gas_continues_at(run_dir, case, newest["cfd_time"])
        this = {"dem_step": newest["dem_step"], "cfd_time": newest["cfd_time"], "superseded": superseded.name,
                "passed_over": passed_over}
        if extended is not None:
            if newest["dem_step"] not in extended.checkpoint_steps():
                echo(f"note: the checkpoint of DEM step {newest['dem_step']} is not one of a run to "
                     f"{end_time:g} s's periodic ones: the extended run will not be its bytes")
            this["end_time"] = {"from": case.end_time, "to": extended.end_time}
            use_inputs(run_dir, extended, newest["cfd_time"])
            case = extended
            echo(f"extended to t = {case.end_time:g} s")
        write_text(run_dir / RESUMES_FILE, json.dumps(resume_history(run_dir) + [this], indent=1) + "\n")
        return execute(case, run_dir, resume_from=newest, echo=echo, locked=True)


def run_if_needed(case: RunCase, run_dir: Path, *, echo=print, exact: bool = False) -> dict | None:
    """Run unless a complete run of the same inputs is there (then None). An
    unfinished run of the same inputs goes on from its newest complete
    checkpoint (exact: its newest periodic one) if it has one; otherwise
    it, or a run of other inputs (an older case file or toolkit), is set
    aside first and the case run again; nothing is deleted."""
    state = run_state(case, run_dir)
    if state == "complete":
        echo(f"{run_dir}: complete run of these inputs, skipped")
        return None
    if state != "new":
        ensure_idle(run_dir)
    if state == "incomplete":
        checkpoints.write_manifests(run_dir, case, settled_only=True, ended=True)
        if checkpoints.newest_complete(run_dir, _periodic(case) if exact else None)[0]:
            echo(f"{run_dir}: unfinished run, resumed from its newest {'periodic ' if exact else ''}checkpoint")
            return resume(run_dir, echo=echo, exact=exact)
    if state == "different":
        echo(f"{run_dir}: a run of other inputs, kept as {set_aside(run_dir, 'other-inputs')}; running")
    elif state == "incomplete":
        echo(f"{run_dir}: unfinished run kept as {set_aside(run_dir)}; running again")
    return run(case, run_dir, echo=echo)


def extended_case(case: RunCase, end_time: float) -> RunCase:
    """The run's inputs with a later end time (CaseError if it is not later
    or not a whole number of CFD steps)."""
    if not (isinstance(end_time, (int, float)) and end_time > case.end_time):
        raise CaseError(f"--end-time: {end_time!r} s is not later than the run's end time {case.end_time:g} s")
    longer = dataclasses.replace(case, end_time=float(end_time))
    problems = longer.problems()
    if problems:
        raise CaseError.listing("--end-time", problems)
    return longer


def use_inputs(run_dir: Path, case: RunCase, gas_start: str) -> None:
    """The run's inputs from here on: inputs.json and the gas case's
    dictionaries, the gas starting at the time folder ``gas_start`` (the
    DEM input is written at the launch)."""
    write_inputs(run_dir, case)
    gas_continues_at(run_dir, case, gas_start)


def gas_continues_at(run_dir: Path, case: RunCase, time_name: str) -> None:
    """The gas case's dictionaries as the toolkit writes them today, with the
    run's inputs, pcddFoam starting from the time folder ``time_name``."""
    renew_dictionaries(Path(run_dir) / "cfd", gas_case_of(case))
    start_gas_at(run_dir, time_name)


def _periodic(case: RunCase) -> set[int]:
    return set(case.checkpoint_steps())


def _new_superseded(run_dir: Path) -> Path:
    k = 1
    while (run_dir / f"superseded-{k}").exists():
        k += 1
    folder = run_dir / f"superseded-{k}"
    folder.mkdir()
    return folder


def _move(run_dir: Path, path: Path, into: Path) -> None:
    target = into / path.relative_to(run_dir)
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.move(str(path), str(target))


def _copy(run_dir: Path, path: Path, into: Path) -> None:
    if path.is_file():
        target = into / path.relative_to(run_dir)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, target)


def set_aside_after(run_dir: Path, case, step: int, gas_time: float) -> Path:
    """Move what was written after the checkpoint (DEM step `step`, gas time
    `gas_time`) into a new superseded-K folder; cut the series files."""
    into = _new_superseded(run_dir)
    t_dem = step * case.dem_dt
    tol = 1e-9 * case.dem_dt

    def after_gas_time(t: float) -> bool:
        return t > gas_time * (1 + 1e-9)

    if (run_dir / "summary.json").exists():
        _move(run_dir, run_dir / "summary.json", into)
    for snap_step, path in run_outputs.snapshot_files(run_dir):
        if snap_step >= step:
            _move(run_dir, path, into)
    for path in (run_dir / "vtk").glob("particles_*.vtu"):
        m = re.fullmatch(r"particles_(\d+)\.vtu", path.name)
        if m and int(m.group(1)) >= step:
            _move(run_dir, path, into)
    for path in (run_dir / "vtk").glob("gas_*.vtu"):
        if _is_number(path.name[4:-4]) and after_gas_time(float(path.name[4:-4])):
            _move(run_dir, path, into)
    for time, folder in foam_io.time_folders(run_dir / "cfd", decomposed=True):
        if after_gas_time(time):
            _move(run_dir, folder, into)
    time_series.cut(run_dir, case, step, gas_time, into)
    for later in [s for s in checkpoints.restart_steps(run_dir) if s > step]:
        _move(run_dir, run_dir / "dem" / "checkpoints" / f"dem.{later}.restart", into)
        manifest = run_dir / "checkpoints" / f"ckpt-{later}.json"
        if manifest.exists():
            _move(run_dir, manifest, into)
    dem, cfd = run_dir / "dem", run_dir / "cfd"
    probes = cfd / "postProcessing" / "porosityProbes.csv"
    gas_steps = cfd / foam_io.GAS_STEPS
    for path in (dem / "log.liggghts", dem / "screen.txt", cfd / "log.pcddFoam", dem / "outlet_flux.csv",
                 dem / "outlet_removed.csv", probes, gas_steps):
        _copy(run_dir, path, into)
    _keep_rows(dem / "outlet_flux.csv", lambda row: float(row["window_end"]) <= t_dem + tol)
    _keep_rows(dem / "outlet_removed.csv", lambda row: int(row["step"]) <= step)
    # A gas step's probe row carries the time of its start: the checkpoint
    # holds the steps up to gas_time.
    _keep_lines(probes, lambda values: float(values[0]) < gas_time - 0.5 * case.cfd_dt)
    # A gas step's row carries the time at its end.
    _keep_lines(gas_steps, lambda values: not after_gas_time(float(values[0])))
    note = f"[liggfoam: the stopped run's log went on from here; its copy is in {into.name}]\n"
    _cut_log(dem / "log.liggghts", note, lambda words: len(words) > 1 and words[0].isdigit() and int(words[0]) > step
             and _is_number(words[1]))
    _cut_log(cfd / "log.pcddFoam", note, lambda words: len(words) > 2 and words[:2] == ["Time", "="]
             and _is_number(words[2]) and after_gas_time(float(words[2])))
    return into


def _is_number(text: str) -> bool:
    try:
        value = float(text)
    except ValueError:
        return False
    return value == value  # not NaN


def _keep_rows(path: Path, keep) -> None:
    """Keep the header and the CSV rows `keep` accepts."""
    if not path.is_file():
        return
    with open(path, newline="") as f:
        lines = f.read().splitlines(keepends=True)
    if not lines:
        return
    names = next(csv.reader([lines[0]]))
    kept = [lines[0]] + [line for line in lines[1:]
                         if line.strip() and keep(dict(zip(names, next(csv.reader([line])))))]
    path.write_text("".join(kept))


def _keep_lines(path: Path, keep) -> None:
    """Keep comment and header lines and the rows `keep` accepts (by
    comma-separated values)."""
    if not path.is_file():
        return
    kept = []
    for line in path.read_text().splitlines(keepends=True):
        words = line.strip().split(",")
        if not _is_number(words[0]) or keep(words):
            kept.append(line)
    path.write_text("".join(kept))


def _cut_log(path: Path, note: str, is_after) -> None:
    """Cut a log before its first line of a step after the checkpoint."""
    if not path.is_file():
        return
    lines = path.read_text(errors="replace").splitlines(keepends=True)
    for n, line in enumerate(lines):
        if is_after(line.split()):
            lines = lines[:n] + [note]
            break
    path.write_text("".join(lines))


def start_gas_at(run_dir: Path, time_name: str) -> None:
    """pcddFoam continues from the checkpoint's time folder."""
    control = Path(run_dir) / "cfd" / "system" / "controlDict"
    text = control.read_text()
    new, n = re.subn(r"^startTime\s+[^;]*;", f"startTime       {time_name};", text, count=1, flags=re.MULTILINE)
    if n != 1:
        raise ResumeError(f"{control}: no startTime entry")
    control.write_text(new)

