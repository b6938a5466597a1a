"""Every entry of the gas case's system/caseParameters is read, and read
without a default of the gas side's own: with any one entry taken out of
the generated dictionary (a planted removal), the case template's
dictionaries or pcddFoam stop with an error that names it. A solver read
that falls back to a default, or an entry nothing reads, fails here."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from liggfoam.base import paths
from liggfoam.inputs.foam_case import GasCase, mesh_case, write_case

# A small case of a few steps, meshed once; each removal runs on a copy.
CASE = GasCase(nx=4, ny=8, height=8e-3, cfd_dt=2e-6, end_time=4e-6, cfd_write_every=1, probe_every=1,
               probe_height=4e-3, probe_bins=4)
#: The template's dictionaries pcddFoam does not read (a removal from them
#: shows when OpenFOAM expands them).
NOT_READ_BY_THE_SOLVER = ("system/blockMeshDict", "system/decomposeParDict")


def entries(text: str) -> list[str]:
    return re.findall(r"^(\w+)\s", text, re.MULTILINE)


@pytest.fixture(scope="module")
def meshed(tmp_path_factory):
    case_dir = write_case(tmp_path_factory.mktemp("keys") / "meshed", CASE)
    mesh_case(case_dir)
    return case_dir


def _run(command, case_dir):
    return subprocess.run(command, cwd=case_dir, capture_output=True, text=True, env=paths.openfoam_env(),
                          timeout=120)


def test_the_whole_dictionary_runs(meshed):
    result = _run([str(paths.executable("pcddFoam")), "-case", str(meshed)], meshed)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]


@pytest.mark.parametrize("key", entries(CASE.dictionary()))
def test_a_missing_entry_is_an_error_naming_it(meshed, tmp_path, key):
    case_dir = shutil.copytree(meshed, tmp_path / "case")
    parameters = case_dir / "system" / "caseParameters"
    text = parameters.read_text()
    parameters.write_text(re.sub(rf"^{key}\s.*\n", "", text, count=1, flags=re.MULTILINE))
    assert key not in entries(parameters.read_text())
    result = _run([str(paths.executable("pcddFoam")), "-case", str(case_dir)], case_dir)
    output = result.stdout + result.stderr
    if result.returncode == 0:
        for name in NOT_READ_BY_THE_SOLVER:
            result = _run(["foamDictionary", "-case", str(case_dir), "-expand", name], case_dir)
            output = result.stdout + result.stderr
            if result.returncode != 0:
                break
    assert result.returncode != 0, f"{key}: nothing failed without it (read with a default, or not read)"
    assert re.search(rf"\b{key}\b", output), f"{key}: the error does not name it:\n{output[-1500:]}"


def test_the_solvers_coupling_weights_are_the_reference_kernels(meshed, tmp_path):
    """The couplingWeights family pcddFoam holds (its run-time selection
    table, listed when a name is none of it) is the reference kernels'."""
    from liggfoam.models import kernels

    case_dir = shutil.copytree(meshed, tmp_path / "case")
    parameters = case_dir / "system" / "caseParameters"
    parameters.write_text(re.sub(r"^couplingWeights\s.*$", "couplingWeights   nosuch;", parameters.read_text(),
                                 flags=re.MULTILINE))
    result = _run([str(paths.executable("pcddFoam")), "-case", str(case_dir)], case_dir)
    assert result.returncode != 0
    listed = re.search(r"couplingWeights nosuch is none of\s*\d+\s*\(([^)]*)\)", result.stdout + result.stderr)
    assert listed, (result.stdout + result.stderr)[-1500:]
    assert sorted(listed.group(1).split()) == sorted(kernels.COUPLING_WEIGHTS)
