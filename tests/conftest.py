"""Shared helpers of the test suite. The executables are built by 'make test'
before pytest starts; a test that finds one missing fails with that message."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from liggfoam import paths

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
