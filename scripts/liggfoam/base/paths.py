"""Where the toolkit's files and executables are, and the environment they run in."""

from __future__ import annotations

import os
from pathlib import Path

#: The project root: scripts/liggfoam/base/paths.py -> three folders up from base/.
ROOT = Path(__file__).resolve().parents[3]
BUILD_BIN = ROOT / "build" / "bin"
CASES = ROOT / "cases"
TEMPLATE_OPENFOAM = CASES / "template" / "openfoam"

#: OpenFOAM's run-time files (etc/controlDict) as Debian installs them.
OPENFOAM_PROJECT_DIR = Path("/usr/share/openfoam")


def executable(name: str) -> Path:
    """A built toolkit executable (``pcddFoam``, ``liggghts-pcdd``); clear error if absent."""
    path = BUILD_BIN / name
    if not path.is_file():
        raise FileNotFoundError(f"{path} is not built: run 'make build' in {ROOT}")
    return path


def openfoam_env(base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for running OpenFOAM's and the toolkit's solvers (with
    Debian's packages only WM_PROJECT_DIR is needed)."""
    env = dict(os.environ if base is None else base)
    env["WM_PROJECT_DIR"] = str(OPENFOAM_PROJECT_DIR)
    # Without a project version OpenFOAM prints a warning for every etc lookup.
    env.setdefault("WM_PROJECT_VERSION", "v1912")
    return env
