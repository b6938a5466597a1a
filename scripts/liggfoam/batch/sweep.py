"""Batches: a sweep of runs of one base case, K at a time, restartable.

A sweep file (TOML; paths relative to it):

    base = "../../cases/case1"     # the case every run starts from
    out = "../../runs/sweep"       # one run folder per combination in here
    parallel = 1                   # runs at a time
    [set]                          # values every run overrides
    end_time = 0.1
    [vary]                         # every combination of these
    inlet_velocity = [1.7, 2.1, 2.5, 3.0]
    hamaker = [0.0, 1e-21, 1e-20, 1e-19]
    drag_model = ["pcdd", "wenyu-cell"]
    [variants.mirror_none]         # named sets of values, one run each
    mirror = "none"                # (one input at a time: a sensitivity
    [variants.bilinear]            # table); with [vary] too, every
    coupling_weights = "bilinear"  # combination of both

Every combination is validated before the first run starts. A run whose
folder holds a complete run of the same inputs is skipped; an unfinished one
(killed, failed) is set aside and run again. Each run is a `liggfoam run`
process (it dies with the batch), then post-processed and reported; the
batch table OUT/batch_summary.csv and its plots are rewritten after each.
"""

from __future__ import annotations

import itertools
import os
import re
import signal
import subprocess
import sys
import threading
import time
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..base import paths
from ..base.atomic_files import write_csv
from ..models import kernels
from ..runs import launch, run_outputs, run_folder
from ..inputs.case import load_case
from ..base.errors import CaseError
from ..analysis.compare import post_numbers

_KNOWN_KEYS = {"base", "out", "parallel", "set", "vary", "variants"}


@dataclass(frozen=True)
class SweepRun:
    name: str
    folder: Path
    base: Path
    values: dict  # every override: [set] and this combination of [vary]
    varied: dict  # this combination of [vary] (and the variant's values)
    variant: str | None = None  # its [variants] name


@dataclass(frozen=True)
class Sweep:
    path: Path
    base: Path
    out: Path
    parallel: int
    fixed: dict
    vary: dict
    variants: dict = None  # name -> values; none: one run per combination of vary

    def with_parallel(self, k: int) -> "Sweep":
        if k < 1:
            raise CaseError(f"--parallel: must be >= 1, got {k}")
        return replace(self, parallel=k)

    def runs(self) -> list[SweepRun]:
        keys = list(self.vary)
        out = []
        for variant, chosen in (self.variants or {None: {}}).items():
            for combo in itertools.product(*(self.vary[k] for k in keys)):
                varied = {**chosen, **dict(zip(keys, combo))}
                parts = ([variant] if variant else []) + [f"{k}={_label(v)}" for k, v in zip(keys, combo)]
                name = "_".join(parts) or self.base.name
                out.append(SweepRun(name, self.out / name, self.base, {**self.fixed, **varied}, varied, variant))
        return out


def _label(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def load_sweep(path: Path, *, check_cases: bool = True) -> Sweep:
    """Read and check a sweep file, and (check_cases) every run's case, all
    problems at once."""
    path = Path(path).resolve()
    if not path.is_file():
        raise CaseError(f"{path}: no such sweep file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise CaseError(f"{path}: not valid TOML: {error}") from None
    problems = [f"{k}: unknown key (known: {', '.join(sorted(_KNOWN_KEYS))})" for k in sorted(set(data) - _KNOWN_KEYS)]
    for key in ("base", "out"):
        if not isinstance(data.get(key), str):
            problems.append(f"{key}: a path (string) is required")
    parallel = data.get("parallel", 1)
    if not (isinstance(parallel, int) and parallel >= 1):
        problems.append(f"parallel: must be a whole number >= 1, got {parallel!r}")
    vary = data.get("vary", {})
    for key, values in vary.items():
        if not (isinstance(values, list) and values):
            problems.append(f"vary.{key}: must be a non-empty list of values")
    variants = data.get("variants", {})
    for name, values in variants.items():
        if not (isinstance(values, dict) and values and all(not isinstance(v, dict) for v in values.values())):
            problems.append(f"variants.{name}: must be a table of case keys and values")
        elif not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]*", name):
            problems.append(f"variants.{name}: a run folder's name: letters, digits, _ . + - only")
    if problems:
        raise CaseError.listing(path, problems)
    sweep = Sweep(path, (path.parent / data["base"]).resolve(), (path.parent / data["out"]).resolve(),
                  parallel, dict(data.get("set", {})), dict(vary), dict(variants) or None)
    for item in sweep.runs() if check_cases else ():
        try:
            load_case(sweep.base, item.values, overrides_from="the sweep file")
        except CaseError as error:
            problems.append(f"run {item.name}: {error}")
    if problems:
        raise CaseError.listing(path, problems)
    return sweep


def state_of(item: SweepRun) -> str:
    """A run folder's state (run_folder.run_state), 'complete, not reported',
    or 'invalid case' (its inputs no longer pass their checks)."""
    try:
        case = load_case(item.base, item.values)
    except CaseError:
        return "invalid case"
    state = run_folder.run_state(case, item.folder)
    if state == "complete" and not (item.folder / "report.html").is_file():
        return "complete, not reported"
    return state


def all_complete(sweep: Sweep) -> bool:
    return all(state_of(item) == "complete" for item in sweep.runs())


def _start(item: SweepRun, log_dir: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "liggfoam.cli", "run", str(item.base), "--out", str(item.folder), "--if-needed"]
    for key, value in item.values.items():
        cmd += ["--set", f"{key}={value!r}" if isinstance(value, float) else f"{key}={value}"]
    log = open(log_dir / f"{item.name}.log", "a")
    env = dict(os.environ, PYTHONPATH=str(paths.ROOT / "scripts"))  # this copy of the package, installed or not
    # Its own session: a Ctrl-C at the terminal reaches the batch alone, which
    # asks each run once to stop (a second signal would kill its codes).
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True, preexec_fn=launch.die_with_parent)


class _StopRequests:
    """SIGINT or SIGTERM to the batch, or a run stopped by its STOP file: no
    new run starts, and each running run is asked once to stop cleanly."""

    def __init__(self):
        self.why = ""
        self._previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._previous = {sig: signal.signal(sig, self._note) for sig in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _note(self, signum, _frame):
        self.why = self.why or signal.Signals(signum).name


def run_batch(sweep: Sweep, *, echo=print) -> Path:
    """Run every run of the sweep that is not complete, K at a time; write the
    batch table and plots. Returns the table's path. Stopped (a signal, or
    a run's STOP file), the running runs stop with a checkpoint and no other
    starts: a rerun of the batch goes on from there."""
    from ..analysis import report

    sweep.out.mkdir(parents=True, exist_ok=True)
    log_dir = sweep.out / "logs"
    log_dir.mkdir(exist_ok=True)
    pending, running, asked = [], {}, set()
    for item in sweep.runs():
        state = state_of(item)
        if state == "complete":
            echo(f"skip {item.name}: complete")
        elif state == "complete, not reported":
            echo(f"report {item.name}: {report.make_report(item.folder)}")
        elif state == "different":
            raise FileExistsError(f"{item.folder} holds a run of other inputs; move it or change 'out'")
        else:
            pending.append(item)
    stopped = []
    with _StopRequests() as stop:
        while (pending and not stop.why) or running:
            while pending and not stop.why and len(running) < sweep.parallel:
                item = pending.pop(0)
                echo(f"start {item.name} "
                     f"({'resuming after an unfinished run' if state_of(item) == 'incomplete' else 'new'})")
                running[item.name] = (item, _start(item, log_dir), time.monotonic())
            if stop.why:
                for name, (_, proc, _) in running.items():
                    if name not in asked and proc.poll() is None:
                        proc.send_signal(signal.SIGTERM)  # the launcher's clean stop
                        asked.add(name)
            for name, (item, proc, started) in list(running.items()):
                if proc.poll() is None:
                    continue
                del running[name]
                took = time.monotonic() - started
                status = (run_outputs.load_summary(item.folder) or {}).get("status")
                if proc.returncode == 0:
                    echo(f"done {name} in {took:.0f} s; report {report.make_report(item.folder)}")
                elif status == "stopped":
                    stopped.append(name)
                    echo(f"stopped {name} after {took:.0f} s, with a checkpoint (resumable)")
                    stop.why = stop.why or f"{name} was stopped"
                else:
                    echo(f"FAILED {name} (exit {proc.returncode}, {took:.0f} s): see {log_dir / (name + '.log')}")
                write_table(sweep)
            time.sleep(0.2)
    if stop.why:
        echo(f"batch stopped ({stop.why}): {len(stopped)} run(s) stopped with a checkpoint, {len(pending)} not "
             f"started; continue with: liggfoam batch {sweep.path}")
    return write_table(sweep)


_COLUMNS = ("status", "simulated_time", "G_s_mean", "G_s_star", "eps_bar", "fraction_down", "downward_flux",
            "mean_clusters", "mean_slugs", "wall_s")


def _row(item: SweepRun) -> dict:
    row = {k: "" for k in _COLUMNS}
    summary = run_outputs.load_summary(item.folder) if item.folder.is_dir() else None
    row["status"] = summary["status"] if summary else ("not started" if not item.folder.exists() else "unfinished")
    post_file = item.folder / "post" / "summary.json"
    if summary and post_file.is_file():
        import json
        numbers = post_numbers(json.loads(post_file.read_text()))
        row.update({k: numbers[k] for k in _COLUMNS if k in numbers}, wall_s=run_outputs.wall_time(item.folder))
    return row


def write_table(sweep: Sweep) -> Path:
    """OUT/batch_summary.csv (one row per run) and the plots beside it."""
    items = sweep.runs()
    keys = list(sweep.vary)
    path = sweep.out / "batch_summary.csv"
    rows = [(item, _row(item)) for item in items]
    named = ["variant"] if sweep.variants else []
    write_csv(path, ["run"] + named + keys + list(_COLUMNS),
              ([item.name] + ([item.variant] if named else []) + [item.varied[k] for k in keys]
               + list(row.values()) for item, row in rows),
              float_format=".6g")
    _plot(sweep, rows)
    return path


def _plot(sweep: Sweep, rows) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        base = load_case(sweep.base, sweep.fixed)
    except CaseError:  # the base case changed since the runs: no correlation curve
        base = None
    others = [k for k in sweep.vary if k != "inlet_velocity"]
    groups: dict[str, list] = {}
    for item, row in rows:
        if row["G_s_mean"] == "" and row["eps_bar"] == "":
            continue
        label = (", ".join(([item.variant] if item.variant else [])
                           + [f"{k}={_label(item.varied[k])}" for k in others])
                 or (base.name if base else sweep.base.name))
        u0 = item.values.get("inlet_velocity", base.inlet_velocity if base else float("nan"))
        groups.setdefault(label, []).append((u0, row["G_s_mean"], row["eps_bar"]))
    for column, name, ylabel in ((1, "gs_vs_u0.png", "mean G_s [kg/(m² s)]"), (2, "eps_bar_vs_u0.png",
                                                                           "eps_bar at H")):
        fig, ax = plt.subplots(figsize=(6, 4))
        for label, points in sorted(groups.items()):
            points = sorted(p for p in points if p[column] not in ("", None))
            if points:
                ax.plot([p[0] for p in points], [p[column] for p in points], "o-", label=label)
        if column == 1 and base is not None:
            u = np.linspace(1.0, 3.5, 100)
            mat = base.material
            ax.plot(u, kernels.saturated_flux(u, mat.diameter, mat.density, base.rho_gas, base.mu_gas,
                                              base.gravity), "k--", label="G_s* correlation")
        ax.set_xlabel("u0 [m/s]")
        ax.set_ylabel(ylabel)
        if groups or column == 1:
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(sweep.out / name, dpi=110)
        plt.close(fig)
