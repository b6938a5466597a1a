"""Case generation: bad parameters are reported all at once, before any run,
and an existing case is never overwritten silently."""

from __future__ import annotations

import re

import pytest

from liggfoam.base.errors import CaseError
from liggfoam.inputs.foam_case import GasCase, case_from_mapping, write_case


def test_every_problem_reported_at_once():
    case = GasCase(width=-1.0, nx=0, cfd_dt=float("nan"), inlet_velocity=float("inf"))
    problems = case.problems()
    keys = sorted(p.split(":")[0] for p in problems)
    assert keys == ["cfd_dt", "inlet_velocity", "nx", "width"]
    with pytest.raises(CaseError, match="width: must be a positive"):
        case.validate()


def test_unknown_keys_are_named():
    with pytest.raises(CaseError, match="unknown gas case keys: inlet_velocty"):
        case_from_mapping({"inlet_velocty": 1.7})


def test_existing_case_is_not_overwritten(tmp_path):
    case_dir = write_case(tmp_path / "c", GasCase())
    marker = case_dir / "keep.txt"
    marker.write_text("user data")
    with pytest.raises(FileExistsError):
        write_case(case_dir, GasCase())
    assert marker.read_text() == "user data"
    write_case(case_dir, GasCase(nx=20), force=True)
    assert re.search(r"^nx\s+20;$", (case_dir / "system" / "caseParameters").read_text(), re.MULTILINE)


def test_solver_refuses_porosity_out_of_range(tmp_path, pcdd_foam):
    from liggfoam.inputs.foam_case import mesh_case, run_gas_solver

    case_dir = write_case(tmp_path / "c", GasCase(end_time=4e-6))
    mesh_case(case_dir)
    eps = case_dir / "0" / "eps"
    eps.write_text(eps.read_text().replace("internalField   uniform 1;", "internalField   uniform 1.5;"))
    with pytest.raises(RuntimeError, match=r"eps must lie in \(0, 1\]"):
        run_gas_solver(case_dir)


def test_cfd_step_must_hold_whole_dem_steps(tmp_path, pcdd_foam):
    from liggfoam.inputs.foam_case import mesh_case, run_gas_solver

    assert any(p.startswith("cfd_dt:") and "whole multiple" in p
               for p in GasCase(cfd_dt=3e-6, dem_dt=4e-7).problems())
    # The solver refuses it too, naming both steps (the dictionary edited by hand).
    case_dir = write_case(tmp_path / "c", GasCase(end_time=4e-6))
    mesh_case(case_dir)
    params = case_dir / "system" / "caseParameters"
    params.write_text(re.sub(r"^demDt\s.*$", "demDt 3e-07;", params.read_text(), count=1, flags=re.MULTILINE))
    with pytest.raises(RuntimeError, match="not a whole multiple of demTimeStep"):
        run_gas_solver(case_dir)
