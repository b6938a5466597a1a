"""A run folder in a few lines (`liggfoam info RUN_DIR`): its state, the
simulated time it reached, the inputs that are not the defaults, its newest
checkpoint and the command that continues it."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from . import checkpoints, run_outputs
from ..inputs.case import RunCase
from .code_logs import clock, pace, parse_dem_log
from .run_folder import busy


def run_state(run_dir: Path) -> str:
    """running, or the summary's status (complete, stopped, failed,
    interrupted), or unfinished when there is no summary and nothing runs."""
    if busy(run_dir):
        return "running"
    summary = run_outputs.load_summary(run_dir)
    return "unfinished (no summary: killed, or not started)" if summary is None else summary["status"]


def run_info(run_dir: Path) -> dict:
    run_dir = Path(run_dir)
    case = run_outputs.load_inputs(run_dir)  # FileNotFoundError for a folder that is not a run
    state = run_state(run_dir)
    going = state == "running"
    try:
        log_text = (run_dir / "dem" / "log.liggghts").read_text(errors="replace")
    except OSError:
        log_text = ""
    reached = parse_dem_log(log_text).get("time")
    defaults = asdict(RunCase())
    changed = {k: v for k, v in asdict(case).items() if v != defaults[k]}
    newest, _ = checkpoints.newest_complete(run_dir) if not going else (None, [])
    info = {"run": str(run_dir), "case": case.name, "state": state, "simulated_time": reached,
            "end_time": case.end_time, "inputs_not_default": changed,
            "newest_checkpoint": newest and {k: newest[k] for k in ("dem_step", "cfd_time")},
            "wall_s": run_outputs.wall_time(run_dir)}
    if going:
        info["pace"] = pace(case, log_text)
    if state not in ("complete", "running"):
        info["continue_with"] = (f"liggfoam run --resume {run_dir}" if newest
                                 else "no checkpoint: run the case again (liggfoam run CASE --out ... --force)")
    return info


def format_info(info: dict) -> str:
    reached = "n/a" if info["simulated_time"] is None else f"{info['simulated_time']:.6g}"
    running = info["state"] == "running"
    legs = "its earlier legs' " if running else ""  # the leg going on has no summary yet
    lines = [f"run {info['run']} (case {info['case']}): {info['state']}",
             f"simulated time {reached} of {info['end_time']:.6g} s"
             + (f", {legs}wall time {info['wall_s']:.0f} s" if info["wall_s"] else ""),
             "inputs not at their defaults: " + (", ".join(f"{k} = {v!r}" for k, v in
                                                          info["inputs_not_default"].items()) or "none")]
    if info.get("pace"):
        lines.append(f"going at {info['pace']['dem_steps_per_s']:.0f} DEM steps/s, ETA {clock(info['pace']['eta_s'])}")
    newest = info["newest_checkpoint"]
    if running:  # its files may be in the middle of being written
        lines.append("newest checkpoint: not checked while the run goes on")
    else:
        lines.append("newest checkpoint: " + (f"DEM step {newest['dem_step']} (t = {newest['cfd_time']} s)"
                                              if newest else "none"))
    if "continue_with" in info:
        lines.append(f"continue with: {info['continue_with']}")
    return "\n".join(lines)
