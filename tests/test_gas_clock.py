"""The check that the two codes' clocks name the same DEM step at every
exchange (liggfoam/clocks.h, applied by pcddFoam to each frame), over a
full-length run: build/bin/gasClockCheck drives case 1's gas case's own
OpenFOAM clock (Time's runTime++, deltaT 2e-6 s) through 312,500 exchanges
(t = 0.625 s) and a million (2 s), against LIGGGHTS's clock (atime + steps
* dt, 8 DEM steps per exchange). An absolute tolerance near round-off once
stopped a full-length run at exchange 295,948: the gas clock's round-off
is measured here to exceed 1e-12 s, and the check must still pass; a clock
one DEM step off must be refused at the first exchange."""

from __future__ import annotations

import os
import re
import subprocess

import pytest

from liggfoam.base import paths
from liggfoam.inputs import foam_case
from liggfoam.inputs.case import RunCase

CHECK = paths.BUILD_BIN / "gasClockCheck"
LINE = re.compile(r"worst difference (\S+) s, (\S+) of a DEM step, first refused (\d+)")


@pytest.fixture(scope="module")
def gas_case(tmp_path_factory):
    case = RunCase()  # case 1: CFD step 2e-6 s, 8 DEM steps of 2.5e-7 s
    assert round(case.cfd_dt / case.dem_dt) == 8
    return foam_case.write_case(tmp_path_factory.mktemp("clock") / "cfd", foam_case.gas_case_of(case))


def _drive(gas_case, *args):
    result = subprocess.run([str(CHECK), "-case", str(gas_case), *map(str, args)], capture_output=True, text=True,
                            timeout=120, env=paths.openfoam_env(dict(os.environ)))
    match = LINE.search(result.stdout)
    assert match, result.stdout + result.stderr
    return result.returncode, float(match.group(1)), float(match.group(2)), int(match.group(3))


@pytest.mark.parametrize("exchanges", [312_500, 1_000_000])
def test_the_clocks_agree_through_a_full_length_run(gas_case, exchanges):
    code, seconds, share, refused = _drive(gas_case, "-exchanges", exchanges, "-demSteps", 8)
    assert code == 0 and refused == 0
    assert share < 0.01  # the check's tolerance, clocks.h
    assert seconds > 1e-12  # the gas clock's round-off is real: a tolerance of 1e-12 s would stop the run
    print(f"\n  {exchanges} exchanges: worst {seconds:.3g} s, {share:.3g} of a DEM step")


def test_a_clock_one_dem_step_off_is_refused_at_once(gas_case):
    code, seconds, share, refused = _drive(gas_case, "-exchanges", 1000, "-demSteps", 8, "-demStart", 1)
    assert code == 1 and refused == 1 and share == pytest.approx(1.0, rel=1e-9)
