"""The fixed-bed pressure gradient of a drag law (liggfoam verify
packed-bed's reference, verification.law_gradient_cells) against Ergun's
equation written here from Ergun (1952): Gidaspow's law below eps = 0.8
on the cell porosity is Ergun's by construction, so the two agree to
round-off at every porosity of a packed bed; a slip taken as superficial
instead of interstitial, or the solid share (1 - eps) / V_p dropped,
fails by tens of per cent."""

from __future__ import annotations

import numpy as np
import pytest

from liggfoam.analysis.verification import law_gradient_cells
from liggfoam.inputs.case import RunCase


def ergun(u0, eps, d, rho, mu):
    return 150 * mu * u0 * (1 - eps) ** 2 / (eps**3 * d**2) + 1.75 * rho * u0**2 * (1 - eps) / (eps**3 * d)


@pytest.mark.parametrize("u0", [1e-3, 0.017, 0.1])
def test_gidaspow_fixed_bed_is_ergun(u0):
    case = RunCase(drag_law="gidaspow", drag_porosity="cell", inlet_velocity=u0, diameter=1.5e-4, density=2500.0)
    eps = np.array([0.40, 0.45, 0.5, 0.6, 0.7, 0.79])
    got = law_gradient_cells(case, eps, eps)
    want = ergun(u0, eps, case.diameter, case.rho_gas, case.mu_gas)
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_cells_without_particles_carry_nothing():
    case = RunCase(drag_law="study", drag_porosity="pcdd", inlet_velocity=0.01)
    eps = np.array([[0.45, 0.9], [1.0, 0.95]])
    seen = np.array([[0.5, np.nan], [np.nan, 0.97]])
    got = law_gradient_cells(case, eps, seen)
    assert got[0, 1] == 0.0 and got[1, 0] == 0.0
    assert got[0, 0] > 0.0 and got[1, 1] > 0.0
    # the porosity the law sees is the particles' (pcdd), not the cell's:
    # the study's law at eps_i 0.5 drags less than at 0.45
    at_cell = law_gradient_cells(case, eps[:1, :1], eps[:1, :1])
    assert got[0, 0] < at_cell[0, 0]
