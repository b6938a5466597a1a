"""What the two codes' logs say: LIGGGHTS's last thermo row, lambda and loop
time; both codes' timing lines by phase; the progress line of a run going
on; the error lines of a failed one."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np

from . import run_outputs
from ..inputs.case import RunCase


def parse_dem_log(text: str) -> dict:
    """The last thermo row of a run's LIGGGHTS log, lambda, and the loop
    time summed over the log's runs (a checkpointed run is several)."""
    out = {}
    table = run_outputs.thermo_table(text)
    if table and len(table["step"]):
        last = {k: float(v[-1]) for k, v in table.items()}
        out.update(step=int(last["step"]), time=last["time"], particles=int(last["particles"]),
                   mean_vy=last["mean_vy"], exchanges=int(last["exchanges"]), exchange_wait_s=last["wait_s"],
                   exchange_pack_s=last["pack_s"], dem_cpu_s=last["cpu_s"])
        # the feed's columns (a periodic riser has no feed: none)
        if "removed" in last:
            out.update(removed=int(last["removed"]), fed=int(last["fed"]), last_G_s=last["last_G_s"])
        if "virtual" in table:
            out["virtual_mean"] = float(table["virtual"].mean())
            out["virtual_max"] = int(table["virtual"].max())
    lam = re.search(r"fix pcdd/drag: lambda = (\S+)", text)
    if lam:
        out["lambda"] = float(lam.group(1))
    plain = re.search(r"fix pcdd/drag: without virtual particles lambda = (\S+)", text)
    if plain:
        out["lambda_without_virtual"] = float(plain.group(1))
    loops = re.findall(r"Loop time of (\S+) on \d+ procs for \d+ steps", text)
    if loops:
        out["dem_loop_s"] = sum(map(float, loops))
    return out


_DEM_PHASES = re.compile(r"^fix (\S+) timing: (.*)$", re.MULTILINE)
# LIGGGHTS's own breakdown of the loop ("Pair  time (%) = 0.55 (22.9)"); its
# "Other" holds every fix, the toolkit's (timed above) and the stock ones.
_LIGGGHTS_PHASES = re.compile(r"^(Pair|Neigh|Comm|Outpt|Other) +time \(%\) = (\S+)", re.MULTILINE)
_LIGGGHTS_NAMES = {"Pair": "pair forces", "Neigh": "neighbour lists", "Comm": "communication",
                   "Outpt": "output", "Other": "other (integration and all fixes)"}
_CFD_PHASES = re.compile(r"^pcddFoam timing: (.*) \(\d+ steps\)$", re.MULTILINE)
_PHASE = re.compile(r"\s*([^,]+?) (\S+) s(?: \(\d+ calls\))?$")


def parse_phases(dem_text: str, cfd_text: str) -> dict:
    """Seconds per phase of both codes, from their timing lines: DEM keys are
    'FIX PHASE' (the toolkit's fixes) and 'liggghts PART' (LIGGGHTS's own
    loop breakdown), summed over the log's runs; CFD keys pcddFoam's
    phases (its last timing line: one per process)."""
    def parse(body):
        out = {}
        for part in body.split(","):
            m = _PHASE.match(part)
            if m:
                out[m.group(1).strip()] = float(m.group(2))
        return out
    dem: dict[str, float] = {}
    for fix, body in _DEM_PHASES.findall(dem_text):
        for k, v in parse(body).items():
            dem[f"{fix} {k}"] = dem.get(f"{fix} {k}", 0.0) + v
    for name, seconds in _LIGGGHTS_PHASES.findall(dem_text):
        key = f"liggghts {_LIGGGHTS_NAMES[name]}"
        dem[key] = dem.get(key, 0.0) + float(seconds)
    cfd = _CFD_PHASES.findall(cfd_text)
    return {"dem": dem, "cfd": parse(cfd[-1]) if cfd else {}}


def clock(seconds: float) -> str:
    """h:mm:ss (or 'n/a' for an unknown or endless time)."""
    if not (seconds >= 0 and seconds != float("inf")):
        return "n/a"
    whole = int(round(seconds))
    return f"{whole // 3600}:{whole // 60 % 60:02d}:{whole % 60:02d}"


def pace(case: RunCase, log_text: str) -> dict | None:
    """How fast a run goes by its LIGGGHTS log alone (for `liggfoam info` and
    `batch --status`, which did not start it): DEM steps per wall second over
    the newest LIGGGHTS run of the log (its CPU column restarts at each run
    of a checkpointed chain and at a resume) and the wall time left at that
    rate. None before two thermo rows of one run."""
    table = run_outputs.thermo_table(log_text)
    if not table or len(table["step"]) < 2:
        return None
    restarts = np.flatnonzero(np.diff(table["cpu_s"]) < 0) + 1
    first = int(restarts[-1]) if len(restarts) else 0
    steps, cpu = table["step"][first:], table["cpu_s"][first:]
    if len(steps) < 2 or cpu[-1] <= cpu[0]:
        return None
    rate = float((steps[-1] - steps[0]) / (cpu[-1] - cpu[0]))
    return {"dem_steps_per_s": rate, "eta_s": max(case.dem_steps - float(steps[-1]), 0.0) / rate,
            "time": float(table["time"][-1])}


def progress_state(case: RunCase, dem_log: Path, started: float, start_step: int = 0) -> dict | None:
    """Where a run this process watches is: the simulated time, DEM steps
    per second since it started, the wall time left, particles and the last
    solids flux; None before LIGGGHTS's first thermo row."""
    try:
        info = parse_dem_log(dem_log.read_text(errors="replace"))
    except FileNotFoundError:
        return None
    if "time" not in info:
        return None
    elapsed = time.monotonic() - started
    rate = (info["step"] - start_step) / elapsed if elapsed > 0 else 0.0
    eta = (case.dem_steps - info["step"]) / rate if rate > 0 else float("inf")
    if "last_G_s" in info:
        flux = f"last G_s {info['last_G_s']:.3g} kg/m2s"
    else:  # a periodic riser: the solids' mean flux over the period (slab basis)
        flux = f"solids flux {case.slab_solids_density() * info['mean_vy']:.3g} kg/m2s"
    return {"time": info["time"], "rate": rate, "eta_s": eta, "particles": info["particles"], "flux": flux}


def progress_line(case: RunCase, dem_log: Path, started: float, start_step: int = 0) -> str:
    """One line: how far, how fast, when done, particles, the last outlet flux."""
    state = progress_state(case, dem_log, started, start_step)
    if state is None:
        return "starting (handshake, set-up)"
    frac = min(state["time"] / case.end_time, 1.0)
    bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
    return (f"[{bar}] t = {state['time']:.4g}/{case.end_time:.4g} s, {state['rate']:.0f} DEM steps/s, "
            f"ETA {clock(state['eta_s'])}, {state['particles']} particles, {state['flux']}")


def error_lines(*logs: Path) -> list[str]:
    """The last ten error lines of the logs, each with its log's name."""
    lines = []
    for log in logs:
        if log.exists():
            for line in log.read_text(errors="replace").splitlines():
                if "ERROR" in line or "FOAM FATAL" in line or "couple/socket" in line or "coupling, exchange" in line:
                    lines.append(f"{log.name}: {line.strip()}")
    return lines[-10:]
