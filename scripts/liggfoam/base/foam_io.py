"""Reading OpenFOAM's ASCII output: fields of a time folder and solver logs."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

_NUMBER = r"[-+0-9.eE]+"
#: A "name = number" pair of a solver log line.
_ASSIGNMENT = re.compile(rf"(\w[\w/]*)\s*=\s*({_NUMBER})")


def _field_block(text: str, start: int) -> tuple[np.ndarray, int]:
    """Parse 'uniform v' or 'nonuniform List<T> n ( ... )' from ``text[start:]``."""
    uniform = re.compile(rf"\s*uniform\s+(\(([^)]*)\)|{_NUMBER})\s*;").match(text, start)
    if uniform:
        body = uniform.group(2) if uniform.group(2) is not None else uniform.group(1)
        return np.array(body.split(), dtype=float), uniform.end()
    head = re.compile(r"\s*nonuniform\s+List<(\w+)>\s*(\d+)\s*\(").match(text, start)
    if not head:
        raise ValueError(f"cannot parse field values at: {text[start:start + 60]!r}")
    kind, count = head.group(1), int(head.group(2))
    close = text.index(";", head.end())
    body = text[head.end():close].rsplit(")", 1)[0]
    values = np.array(body.replace("(", " ").replace(")", " ").split(), dtype=float)
    width = {"scalar": 1, "vector": 3, "symmTensor": 6, "tensor": 9}[kind]
    if values.size != count * width:
        raise ValueError(f"expected {count} {kind} values, found {values.size // width}")
    return values.reshape(count, width) if width > 1 else values, close + 1


def read_internal_field(path: Path) -> np.ndarray:
    """Cell values of an OpenFOAM volume field file: shape (ncells,) or (ncells, 3)."""
    text = Path(path).read_text()
    match = re.search(r"^internalField", text, re.MULTILINE)
    if not match:
        raise ValueError(f"{path}: no internalField")
    values, _ = _field_block(text, match.end())
    return values


def read_patch_field(path: Path, patch: str) -> np.ndarray:
    """The 'value' entry of one patch of a field file (face values of the patch)."""
    text = Path(path).read_text()
    match = re.search(rf"^\s*{re.escape(patch)}\s*\{{", text, re.MULTILINE)
    if not match:
        raise ValueError(f"{path}: no patch {patch!r}")
    value = re.compile(r"\bvalue\b").search(text, match.end())
    end = text.index("}", match.end())
    if not value or value.start() > end:
        raise ValueError(f"{path}: patch {patch!r} has no value entry")
    values, _ = _field_block(text, value.end())
    return values


def read_label_list(path: Path) -> np.ndarray:
    """An OpenFOAM labelList file (polyMesh/owner, neighbour) as integers."""
    text = Path(path).read_text()
    body = text[text.index("}", text.index("FoamFile")) + 1:]
    body = re.sub(r"//.*", "", body)
    head = re.compile(r"\s*(\d+)\s*\(").match(body)
    if not head:
        raise ValueError(f"{path}: no label list")
    count = int(head.group(1))
    values = np.array(body[head.end():body.index(")", head.end())].split(), dtype=np.int64)
    if values.size != count:
        raise ValueError(f"{path}: expected {count} labels, found {values.size}")
    return values


def time_folders(case_dir: Path, *, decomposed: bool = False) -> list[tuple[float, Path]]:
    """(time, folder) of every time folder of an OpenFOAM case, in time order
    (0 included); `decomposed`: those of its processorK/ cases as well
    (after the case's own, processor by processor); [] if the case folder
    does not exist."""
    case_dir = Path(case_dir)
    cases = [case_dir] + (sorted(p for p in case_dir.glob("processor*") if p.is_dir()) if decomposed else [])
    out = []
    for case in cases:
        if not case.is_dir():
            continue
        found = []
        for child in case.iterdir():
            if child.is_dir():
                try:
                    found.append((float(child.name), child))
                except ValueError:
                    pass
        out += sorted(found)
    return out


def _record(line: str, key: str) -> dict[str, float]:
    """The 'name = number' pairs of a 'key: ...' log line."""
    return {k: float(v) for k, v in _ASSIGNMENT.findall(line[len(key) + 1:])}


def step_log_records(lines, *keys: str) -> dict[str, tuple[np.ndarray, list[dict[str, float]]]]:
    """The 'key: a = 1 b = 2 ...' lines of a solver log (an iterable of its
    lines: a file or text.splitlines()), each with the time of its step (the
    'Time = t' line before it), in time order; a line before any step is
    left out, and where a continued run's log repeats a step the last line
    of that time wins. By key, in one pass over the lines: (times, records)."""
    by_key, now = {key: {} for key in keys}, None
    for line in lines:
        if line.startswith("Time = "):
            now = float(line.split()[2])
        elif now is not None:
            for key in keys:
                if line.startswith(key + ":"):
                    by_key[key][now] = _record(line, key)
                    break
    records = {}
    for key, by_time in by_key.items():
        order = sorted(by_time)
        records[key] = (np.array(order, float), [by_time[t] for t in order])
    return records


def read_step_log_records(log: Path, *keys: str) -> dict[str, tuple[np.ndarray, list[dict[str, float]]]]:
    """step_log_records of a log file, read line by line (a coupled run's
    log held every step: hundreds of MB); none if there is no file."""
    if not Path(log).is_file():
        return {key: (np.zeros(0), []) for key in keys}
    with open(log, errors="replace") as f:
        return step_log_records((line.rstrip("\n") for line in f), *keys)


def read_log_records(log: Path, key: str) -> list[dict[str, float]]:
    """Every 'key: a = 1 b = 2 ...' line of a solver log as a dict of floats."""
    return [_record(line, key) for line in Path(log).read_text().splitlines() if line.startswith(key + ":")]


#: pcddFoam's table of every gas step, in the case folder.
GAS_STEPS = Path("postProcessing") / "gasSteps.csv"
#: The per-step log lines a run made before the table has instead: for
#: each record, the table's column and the line's name of it.
_GAS_STEPS_IN_LOG = {
    "massBalance": {"pressure_drop": "pressureDrop", "inlet": "inlet", "outlet": "outlet", "imbalance": "imbalance",
                    "mapping_source": "mappingSource"},
    "meanFlowDrive": {"superficial": "superficial", "cells": "cells", "predicted": "predicted", "target": "target",
                      "dpdy": "dpdy", "wall_force_gas": "wallForceOnGas"},
}


def _gas_steps_from_log(log: Path, before: float = np.inf) -> dict[str, np.ndarray]:
    """read_gas_steps' columns from a log's per-step lines (of the steps before ``before``)."""
    columns: dict[str, np.ndarray] = {}
    for record, (times, rows) in read_step_log_records(log, *_GAS_STEPS_IN_LOG).items():
        keep = times < before
        if not keep.any() or ("time" in columns and len(columns["time"]) != keep.sum()):
            continue
        columns["time"] = times[keep]
        columns.update({column: np.array([row.get(name, np.nan) for row, k in zip(rows, keep) if k])
                        for column, name in _GAS_STEPS_IN_LOG[record].items()})
    return columns


def _first_logged_step(log: Path) -> float:
    """The time of the first step a log shows (its head only); inf if none."""
    if not log.is_file():
        return np.inf
    with open(log, errors="replace") as f:
        head = f.read(1 << 20)
    found = re.search(r"^Time = (\S+)$", head, re.MULTILINE)
    return float(found.group(1)) if found else np.inf


def read_gas_steps(cfd_dir: Path) -> dict[str, np.ndarray]:
    """Every gas step of a run: pcddFoam's postProcessing/gasSteps.csv as
    columns (time, pressure_drop, inlet, outlet, imbalance, mapping_source,
    courant_max and, in a periodic riser, the drive's), in time order, the last row of a time
    winning (a continued run repeats some steps; an empty cell is NaN). A
    run made before the table: the same columns from its log's per-step
    lines (no courant_max); one continued since: its log's for the steps
    before the table's first. No steps: a time column of length 0."""
    import pandas as pd

    table, log = Path(cfd_dir) / GAS_STEPS, Path(cfd_dir) / "log.pcddFoam"
    if not table.is_file():
        return _gas_steps_from_log(log) or {"time": np.zeros(0)}
    frame = pd.read_csv(table).drop_duplicates("time", keep="last").sort_values("time")
    columns = {name: frame[name].to_numpy(dtype=float) for name in frame.columns}
    first = (columns["time"][0] if len(columns["time"]) else np.inf) * (1 - 1e-9)
    if _first_logged_step(log) < first:
        earlier = _gas_steps_from_log(log, before=first)
        if earlier:
            columns = {name: np.concatenate([earlier.get(name, np.full(len(earlier["time"]), np.nan)), values])
                       for name, values in columns.items()}
    return columns
