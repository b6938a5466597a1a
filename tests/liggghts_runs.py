"""Running liggghts-pcdd on a generated input in a test's folder and reading
what it printed or dumped."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from liggfoam.base import paths
from liggfoam.base.mpi import run_mpi


def run_liggghts(folder: Path, script: str, ranks: int = 1, name: str = "in", timeout: float = 300,
                 expect_failure: bool = False, env: dict[str, str] | None = None) -> str:
    """Write ``script`` to folder/name.liggghts, run it (with ``env`` added
    to the environment), return the screen output."""
    path = folder / f"{name}.liggghts"
    path.write_text(script)
    log = folder / f"{name}.log"
    code = run_mpi(ranks, [str(paths.executable("liggghts-pcdd")), "-in", path.name, "-log", "none"],
                   cwd=folder, log=log, timeout=timeout, env={**os.environ, **(env or {})})
    text = log.read_text(errors="replace")
    if expect_failure:
        assert code != 0, f"expected {path.name} to fail, it ran:\n{text[-1500:]}"
    else:
        assert code == 0, f"{path.name} failed (exit {code}):\n{text[-3000:]}"
    return text


def _snapshot(block: str) -> tuple[int, np.ndarray]:
    """One snapshot of a 'dump custom' file (the text after its ITEM: TIMESTEP):
    the step, and the rows as an array sorted by atom id."""
    step = int(block.split()[0])
    header, body = block.split("ITEM: ATOMS", 1)[1].split("\n", 1)
    rows = np.array(body.split(), dtype=float).reshape(-1, len(header.split()))
    return step, rows[np.argsort(rows[:, 0], kind="stable")]


def dump_snapshots(path: Path) -> dict[int, np.ndarray]:
    """Every snapshot of a 'dump custom' file: {step: rows sorted by atom id}, in file order."""
    return dict(_snapshot(block) for block in path.read_text().split("ITEM: TIMESTEP")[1:])


def dump_per_atom(ranks_folder: Path, dump_name: str) -> np.ndarray:
    """The last snapshot of a 'dump custom' file as an array, rows sorted by atom id."""
    return _snapshot((ranks_folder / dump_name).read_text().rsplit("ITEM: TIMESTEP", 1)[-1])[1]


def printed(text: str, key: str) -> list[float]:
    """Numbers of the last 'KEY v1 v2 ...' line printed by an input's print command."""
    lines = re.findall(rf"^{re.escape(key)} (.*)$", text, re.MULTILINE)
    assert lines, f"no line starting with {key!r} in the output"
    return [float(v) for v in lines[-1].split()]


def outputs_by_environment(folder: Path, script: str, environments: dict[str, dict[str, str]],
                           output: str) -> dict[str, str]:
    """``script`` run once per named environment (added to this one), each
    in a folder of its own: the text of the file ``output`` each run wrote,
    by name (for comparing the code paths an environment variable picks)."""
    texts = {}
    for name, env in environments.items():
        (folder / name).mkdir()
        run_liggghts(folder / name, script, env=env)
        texts[name] = (folder / name / output).read_text()
    return texts
