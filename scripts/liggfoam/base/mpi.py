"""Launching the codes on their MPI ranks: a small family of launchers,
selected by the case key ``mpi_launcher``.

- ``mpirun``: Open MPI's (the toolkit's build machines). Open MPI pins every
  separately started ``mpirun`` to core 0 by default, so two codes of one
  run would share a core (measured): every launch passes ``--bind-to
  none``, and ``--oversubscribe`` so that a workstation may run more ranks
  than it has cores. Root may run Open MPI only when allowed explicitly;
  the toolkit runs as root on its build machines.
- ``mpiexec``: the MPI standard's form (MPICH, Intel MPI, ...), with the
  implementation's own placement.
- ``srun``: Slurm's, inside a batch job: each code is one job step of
  exactly its ranks (``--exact``), so the two share the job's cores without
  binding, and a job may span nodes (the batch asks Slurm for one task per
  rank instead of one task with all the cores); PMIx starts Open MPI's
  ranks.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from .errors import CaseError


@dataclass(frozen=True)
class Launcher:
    name: str
    meaning: str
    words: Callable[[int], list[str]]  # the launch command's words before the program, for N ranks
    inside_slurm_job: bool = False     # only within a Slurm allocation (SLURM_JOB_ID set)


LAUNCHERS = {launcher.name: launcher for launcher in (
    Launcher("mpirun", "Open MPI's mpirun, without core binding (one node)",
             lambda n: ["mpirun", "-np", str(n), "--bind-to", "none", "--oversubscribe"]),
    Launcher("mpiexec", "the MPI standard's mpiexec -n N (MPICH, Intel MPI; the implementation's placement)",
             lambda n: ["mpiexec", "-n", str(n)]),
    Launcher("srun", "Slurm's srun, inside a batch job: one job step per code, its ranks may span nodes",
             lambda n: ["srun", f"--ntasks={n}", "--cpus-per-task=1", "--exact", "--cpu-bind=none", "--mpi=pmix",
                        "--kill-on-bad-exit=1"], inside_slurm_job=True),
)}


def mpirun_command(np: int, program: Sequence[str], launcher: str = "mpirun") -> list[str]:
    """The command line that runs ``program`` on ``np`` ranks with ``launcher``."""
    if np < 1:
        raise ValueError(f"rank count must be >= 1, got {np}")
    return [*LAUNCHERS[launcher].words(np), *program]


def require_launcher(launcher: str, env: dict[str, str] | None = None) -> None:
    """CaseError if ``launcher`` cannot start the codes here."""
    env = os.environ if env is None else env
    if LAUNCHERS[launcher].inside_slurm_job and "SLURM_JOB_ID" not in env:
        raise CaseError(f"mpi_launcher: {launcher} starts the codes inside a Slurm job "
                        "(liggfoam batch --scheduler slurm); here use mpirun or mpiexec")


def mpi_env(base: dict[str, str] | None = None) -> dict[str, str]:
    env = dict(os.environ if base is None else base)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def run_mpi(np: int, program: Sequence[str], *, cwd: Path, log: Path,
            timeout: float | None = None, env: dict[str, str] | None = None) -> int:
    """Run ``program`` on ``np`` ranks in ``cwd`` (Open MPI's mpirun), output to
    ``log``; returns the exit code."""
    with open(log, "w") as out:
        result = subprocess.run(mpirun_command(np, program), cwd=cwd, stdout=out,
                                stderr=subprocess.STDOUT, env=mpi_env(env), timeout=timeout)
    return result.returncode
