"""Launching the codes under Open MPI.

Open MPI pins every separately started ``mpirun`` to core 0 by default, so
two codes of one run would share a core (measured): every launch here
passes ``--bind-to none``. Root may run Open MPI only when allowed
explicitly; the toolkit runs as root on its build machines.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Sequence


def mpirun_command(np: int, program: Sequence[str]) -> list[str]:
    """The command line that runs ``program`` on ``np`` ranks without core binding."""
    if np < 1:
        raise ValueError(f"rank count must be >= 1, got {np}")
    return ["mpirun", "-np", str(np), "--bind-to", "none", "--oversubscribe", *program]


def mpi_env(base: dict[str, str] | None = None) -> dict[str, str]:
    env = dict(os.environ if base is None else base)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def run_mpi(np: int, program: Sequence[str], *, cwd: Path, log: Path,
            timeout: float | None = None, env: dict[str, str] | None = None) -> int:
    """Run ``program`` on ``np`` ranks in ``cwd``, output to ``log``; returns the exit code."""
    with open(log, "w") as out:
        result = subprocess.run(mpirun_command(np, program), cwd=cwd, stdout=out,
                                stderr=subprocess.STDOUT, env=mpi_env(env), timeout=timeout)
    return result.returncode
