"""The pressure corrections solved directly (pcddFoam's banded LDL^T,
the default on one CFD rank) against OpenFOAM's PCG to a tight tolerance on
the same particle-laden riser: the same pressure and fluxes to PCG's
tolerance, and a gas volume balance closed to round-off. Independent values: PCG's solution, and the inlet flux u0 D d_p
that the outlet flux and the change of gas volume must add up to."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.base.errors import CaseError
from liggfoam.inputs.foam_case import GasCase, mesh_case, run_gas_solver, write_case
from liggfoam.base.foam_io import read_internal_field, read_log_records, time_folders

STEPS, DT, D_P = 40, 2e-6, 54e-6


def _run(folder, solver):
    # 3000 particles in the lowest 15 mm of case 1's riser (solid fraction
    # about 0.35 there, 0 above): cells of eps from 0.55 to 1.
    case = GasCase(particle_source="file", cfd_dt=DT, end_time=STEPS * DT, cfd_write_every=1,
                   p_tolerance=1e-14, pressure_solver=solver)
    case_dir = write_case(folder / solver, case)
    if solver == "PCG":  # the reference: both corrections to the tolerance, like the direct ones
        fv = case_dir / "system" / "fvSolution"
        fv.write_text(fv.read_text().replace("relTol          0.01;", "relTol          0;"))
    x, y = k.random_packing(3000, case.width, 0.015, D_P, seed=3)
    (case_dir / "constant" / "particles").write_text(
        "".join(f"{a!r} {b!r} {D_P / 2!r} 0 0 0\n" for a, b in zip(x, y)))
    mesh_case(case_dir)
    log = run_gas_solver(case_dir)
    return case, case_dir, log


@pytest.fixture(scope="module")
def both(tmp_path_factory, pcdd_foam):
    folder = tmp_path_factory.mktemp("pressure_solver")
    return {solver: _run(folder, solver) for solver in ("direct", "PCG")}


def test_the_direct_solve_closes_the_gas_volume_to_round_off(both):
    case, _case_dir, log = both["direct"]
    text = log.read_text()
    assert text.count("bandedCholesky:  Solving for p") == 2 * STEPS, "both corrections of each step direct"
    inflow = case.inlet_velocity * case.width * case.diameter
    for step, rec in enumerate(read_log_records(log, "massBalance"), start=1):
        # round-off of the face flux sums (about 1e-12 of the inflow here);
        # the iterative solver is held to 1e-8 elsewhere
        assert abs(rec["imbalance"]) <= 1e-11 * inflow, f"step {step}: {rec}"
        assert rec["outlet"] == pytest.approx(inflow, rel=1e-12)  # fixed bed: no change of gas volume


def test_direct_and_pcg_give_the_same_pressure(both):
    """The first step: both corrections from p = 0 (initial residual 1) on
    the same matrices. (Later steps agree less closely: the bed appears at
    once in the first step, a 43 kPa transient that amplifies the last bits
    of its solution in the next step, to 1e-3 of the next pressure drop,
    decaying after that; a run's bed is in place from its start.)"""
    _, direct_dir, _ = both["direct"]
    _, pcg_dir, pcg_log = both["PCG"]
    assert "DICPCG:  Solving for p" in pcg_log.read_text() and "bandedCholesky" not in pcg_log.read_text()
    first_direct, first_pcg = time_folders(direct_dir)[1][1], time_folders(pcg_dir)[1][1]
    assert round(float(first_direct.name) / DT) == 1
    p_direct = read_internal_field(first_direct / "p")
    p_pcg = read_internal_field(first_pcg / "p")
    span = p_pcg.max() - p_pcg.min()
    assert span > 1e4, "the bed's first step holds a pressure drop of tens of kPa"
    # Both to a normalised residual of 1e-12 or below: 2e-13 of the span
    # apart; a wrong factorisation would be of order 1.
    assert np.abs(p_direct - p_pcg).max() <= 1e-9 * span
    u_direct = read_internal_field(first_direct / "U")
    u_pcg = read_internal_field(first_pcg / "U")
    assert np.abs(u_direct - u_pcg).max() <= 1e-9 * np.abs(u_pcg).max()


def test_the_direct_solver_is_refused_on_several_ranks():
    with pytest.raises(CaseError, match="pressure_solver: direct solves one rank's matrix"):
        GasCase(pressure_solver="direct", cfd_ranks=2).validate()
    assert GasCase(pressure_solver="auto", cfd_ranks=2).pressure_solver_name == "PCG"
    assert GasCase(pressure_solver="auto", cfd_ranks=1).pressure_solver_name == "bandedCholesky"
