"""The inventory holds (physics.md 2, "import-and-export balanced"): cases 1
and 3 at their full particle count, 20 ms, with the case's own LIGGGHTS
input (contacts, van der Waals, PCDD drag, the feed) and the gas of the
riser standing in as a uniform upflow at the bed's interstitial velocity
u0 / eps (every particle carried up: more outflow than the coupled start,
the hardest test of the feed). Independent value: the count law. Case 1
(refill): 8230 real particles in the riser at every thermo step; case 3
(rate): one more per CFD step from 8230 until 9600, then 9600; removed and
fed counts differ by exactly that; none waits (a feed that finds no place
stops the run)."""

from __future__ import annotations

import subprocess
from dataclasses import replace

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.base.mpi import mpirun_command, mpi_env

from conftest import thermo_rows

pytestmark = pytest.mark.timeout(3600)  # two full cases at once: minutes, more on a busy machine

END_TIME, THERMO = 0.02, 800


def _standalone_input(case) -> str:
    """The case's LIGGGHTS input with a uniform gas instead of the socket."""
    eps = float(k.eps3d_from_eps2d(1 - case.n_particles * np.pi * case.diameter**2 / 4 / (case.width * case.height)))
    lines = []
    for line in case.liggghts_input("unix:unused").splitlines():
        if line.startswith("fix             couple "):
            continue
        if line.startswith("fix             drag "):
            line += f" gas uniform 0.0 {case.inlet_velocity / eps!r} 0.0 0.0 eps {eps!r}"
        if line.startswith("thermo_style"):
            line = line.replace(" f_couple[1] f_couple[2] f_couple[3]", "")
        lines.append(line)
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def inventories(tmp_path_factory):
    """Both cases at once (one core each): their thermo rows."""
    procs = {}
    for name in ("case1", "case3"):
        case = replace(load_case(paths.CASES / name), end_time=END_TIME, thermo_every=THERMO, dump_every=0)
        folder = tmp_path_factory.mktemp(name)
        (folder / "in.liggghts").write_text(_standalone_input(case))
        log = open(folder / "screen.txt", "w")
        command = mpirun_command(1, [str(paths.executable("liggghts-pcdd")), "-in", "in.liggghts", "-log", "log"])
        procs[name] = (case, folder, log, subprocess.Popen(command, cwd=folder, stdout=log, stderr=subprocess.STDOUT,
                                                          env=mpi_env()))
    out = {}
    try:
        for name, (case, folder, log, proc) in procs.items():
            # about 2.5 minutes on two idle cores; far more on a busy machine
            assert proc.wait(timeout=3600) == 0, (folder / "screen.txt").read_text()[-2000:]
            log.close()
            rows = np.array(thermo_rows((folder / "log").read_text()), dtype=float)
            out[name] = (case, rows)
    finally:
        for _case, _folder, log, proc in procs.values():
            if proc.poll() is None:  # mpirun passes SIGTERM on to LIGGGHTS
                proc.terminate()
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
            log.close()
    return out


def test_refill_holds_the_count_of_case_1(inventories):
    case, rows = inventories["case1"]
    step, particles, removed, fed = rows[:, 0], rows[:, 2], rows[:, 3], rows[:, 4]
    assert len(step) == round(END_TIME / case.dem_dt) // THERMO + 1
    assert (particles == 8230).all(), f"counts seen: {sorted(set(particles))}"
    assert (removed == fed).all()
    assert removed[-1] > 3000, "the test must move a good part of the bed through the outlet"


def test_rate_adds_one_per_cfd_step_then_holds_case_3(inventories):
    case, rows = inventories["case3"]
    step, particles, removed, fed = rows[:, 0], rows[:, 2], rows[:, 3], rows[:, 4]
    want = np.minimum(8230 + step // case.interval, 9600)
    np.testing.assert_array_equal(particles, want)
    np.testing.assert_array_equal(fed - removed, want - 8230)
    assert (particles[step >= (9600 - 8230) * case.interval] == 9600).all() and step[-1] > 1370 * 8
    assert removed[-1] > 3000
