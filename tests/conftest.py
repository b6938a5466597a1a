"""Shared helpers of the test suite. The executables are built by 'make test'
before pytest starts; a test that finds one missing fails with that message."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from liggfoam.base import paths

INPUTS = Path(__file__).parent / "inputs"


@pytest.fixture(scope="session")
def liggghts_pcdd() -> Path:
    return paths.executable("liggghts-pcdd")


@pytest.fixture(scope="session")
def pcdd_foam() -> Path:
    return paths.executable("pcddFoam")


def thermo_rows(log_text: str) -> list[list[str]]:
    """The rows of every thermo table of a LIGGGHTS log, as the printed tokens
    (strings, so that equality means 'to the last printed digit')."""
    rows, in_table, width = [], False, 0
    for line in log_text.splitlines():
        tokens = line.split()
        if tokens and tokens[0] == "Step":
            in_table, width = True, len(tokens)
            continue
        if in_table:
            if len(tokens) == width and re.fullmatch(r"\d+", tokens[0]):
                rows.append(tokens)
            elif line.startswith("Loop time"):
                in_table = False
    return rows


def processes_of(folder: Path, *, environment: bool = False) -> list[int]:
    """PIDs whose command line or working directory is in `folder` (LIGGGHTS
    runs in RUN_DIR/dem with relative paths; pcddFoam gets -case RUN_DIR/cfd),
    or (environment) whose environment names it (a Slurm daemon's jobs)."""
    found = []
    folder = str(folder)
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            cmdline = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            cwd = os.readlink(proc / "cwd")
            environ = (proc / "environ").read_bytes().decode(errors="replace") if environment else ""
        except OSError:
            continue
        if "pytest" not in cmdline and (folder in cmdline or cwd.startswith(folder) or folder in environ):
            found.append(int(proc.name))
    return found
