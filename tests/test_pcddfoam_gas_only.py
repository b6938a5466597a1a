"""pcddFoam without particles (eps = 1): plain incompressible Navier-Stokes
in the pseudo-2D riser of physics.md 3.3, on a case generated from the template.

Independent values: the inlet volume flux u0 D d_p (boundary condition), its
conservation through the domain, and the plane Poiseuille profile of fully
developed laminar flow between two walls."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.inputs.foam_case import GasCase, mesh_case, run_gas_solver, write_case
from liggfoam.base.foam_io import (read_gas_steps, read_internal_field, read_log_records, read_patch_field,
                                   time_folders)


def _run(tmp_path, case: GasCase):
    case_dir = write_case(tmp_path / "case", case)
    mesh_case(case_dir)
    log = run_gas_solver(case_dir)
    return case_dir, log


def test_outlet_flux_equals_inlet_flux(tmp_path, pcdd_foam):
    # The paper's case-1 inlet velocity and CFD step, 300 steps.
    case = GasCase(inlet_velocity=1.7, cfd_dt=2e-6, end_time=300 * 2e-6, cfd_write_every=100)
    case_dir, log = _run(tmp_path, case)
    inflow_bc = case.inlet_velocity * case.width * case.diameter

    steps = read_gas_steps(case_dir)
    assert len(steps["time"]) == case.steps, f"expected a row per step in gasSteps.csv, got {len(steps['time'])}"
    np.testing.assert_allclose(steps["inlet"], inflow_bc, rtol=1e-12)
    assert np.all(np.abs(steps["outlet"] - steps["inlet"]) <= 1e-8 * steps["inlet"])
    # the log's whole blocks: the first step and each write (gas_log_every 0)
    balance = read_log_records(log, "massBalance")
    assert [r["outlet"] for r in balance] == pytest.approx(steps["outlet"][[0, 99, 199, 299]], rel=1e-15)

    # The same from the written face fluxes, independent of the solver's log.
    written = [f for _, f in time_folders(case_dir)[1:]]
    assert [round(float(t.name) / case.cfd_dt) for t in written] == [100, 200, 300]
    for folder in written:
        inlet = -read_patch_field(folder / "epsPhi", "inlet").sum()
        outlet = read_patch_field(folder / "epsPhi", "outlet").sum()
        assert inlet == pytest.approx(inflow_bc, rel=1e-12)
        assert abs(outlet - inlet) <= 1e-8 * inlet, f"t = {folder.name}: in {inlet}, out {outlet}"


def test_the_log_shows_a_step_every_gas_log_every_steps(tmp_path, pcdd_foam):
    """gas_log_every 7: the log's whole blocks (time, residuals, balance)
    on the first step and every 7th; the table still a row for every step."""
    case = GasCase(inlet_velocity=1.7, cfd_dt=2e-6, end_time=30 * 2e-6, cfd_write_every=100, gas_log_every=7)
    case_dir, log = _run(tmp_path, case)
    text = log.read_text()
    shown = [round(float(line.split()[2]) / case.cfd_dt) for line in text.splitlines() if line.startswith("Time = ")]
    assert shown == [1, 7, 14, 21, 28]
    assert text.count("Solving for Ux") == len(shown), "the solvers' lines of the shown steps only"
    assert text.count("ExecutionTime = ") == len(shown) + 1, "and the run's execution time at its end"
    np.testing.assert_allclose(read_gas_steps(case_dir)["time"], np.arange(1, 31) * case.cfd_dt, rtol=1e-12)


def test_developed_profile_is_plane_poiseuille(tmp_path, pcdd_foam):
    # Re = u0 D / nu = 9.4: the entry length is about one width, the viscous
    # time (D/pi)^2/nu = 0.047 s; 0.4 s is 8.5 of those, and CFL = 0.3.
    case = GasCase(inlet_velocity=0.05, cfd_dt=1e-3, end_time=0.4, cfd_write_every=100)
    case_dir, _ = _run(tmp_path, case)
    last = time_folders(case_dir)[-1][1]
    assert float(last.name) == pytest.approx(case.end_time)

    uy = read_internal_field(last / "U")[:, 1].reshape(case.ny, case.nx)  # blockMesh: x fastest
    dx, dy = case.width / case.nx, case.height / case.ny
    y = (np.arange(case.ny) + 0.5) * dy
    near_outlet = uy[(y > 0.85 * case.height)]

    # Plane Poiseuille u = 6 u0 x (D - x) / D^2, averaged over each cell.
    def antiderivative(x):
        return 6 * case.inlet_velocity / case.width**2 * (case.width * x**2 / 2 - x**3 / 3)
    edges = np.arange(case.nx + 1) * dx
    poiseuille = (antiderivative(edges[1:]) - antiderivative(edges[:-1])) / dx
    u_max = 1.5 * case.inlet_velocity

    error = np.abs(near_outlet - poiseuille).max() / u_max
    assert error < 0.02, f"max deviation from Poiseuille {error:.2%} of u_max (tolerance 2 %)"
    # Mass: in the developed region each row's mean is the inlet velocity.
    np.testing.assert_allclose(near_outlet.mean(axis=1), case.inlet_velocity, rtol=1e-6)
    # The profile is developed: the row at 0.85 L equals the outlet row.
    np.testing.assert_allclose(near_outlet[0], near_outlet[-1], rtol=1e-6)
