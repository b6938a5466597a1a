"""The gas takes the particles' drag semi-implicitly (pcddFoam's
dragCoupling). Independent value: the stability limit of an explicit
interphase source, dt K / (rho_g eps) below about 1 (K the particles' drag
coefficients per cell volume). The smoke riser with 400 particles, the Wen &
Yu law and a gas ten times lighter and more viscous has that number at 6 in
a typical cell and 13 in the densest (computed here from the initial
particles): the explicit scheme must blow up there (a numerical guard stops
it), the semi-implicit one must run through with its gas Courant number
bounded, its gas mass balance to 1e-8 of the inlet flux, and its implicit
part of the exchange, -K (U - U^n), small against the drag over the run
(below 5 % of it in the sum, 1.2 % measured: the gas changes little per step).

Where both are stable (the smoke riser as it is, the number at most 0.05)
the two schemes are two discretisations of one equation: the particles'
mean drag over the run must agree within 2 % (0.4 % measured; the same
seed, so no noise between them). Splitting -K (U - U^n) between the cell
(K U, implicit) and the face fluxes (K U^n, with the body forces) made the
semi-implicit drag 9 % lower, a bias that did not shrink with the step."""

from __future__ import annotations

import re

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.base.foam_io import read_log_records
from liggfoam.runs.launch import run

SMOKE = paths.CASES / "smoke"
STIFF = {"drag_model": "pcdd-wenyu", "n_particles": 400, "rho_gas": 0.128, "mu_gas": 1.7e-4}


def _quiet(*_args, **_kw):
    pass


def _vector(line: str, key: str) -> np.ndarray:
    match = re.search(rf"{key} = \((\S+) (\S+) (\S+)\)", line)
    assert match, f"no {key} in {line!r}"
    return np.array([float(v) for v in match.groups()])


def coupling_numbers(case) -> np.ndarray:
    """dt K / (rho_g eps) per cell for the initial particles, K from the Stokes
    part of the Wen & Yu law (3 pi mu d eps_i^-3.7; the Re factor only adds)."""
    x, y = (np.asarray(v) for v in case.initial_packing())
    d = case.diameter
    lam = k.pcdd_lambda(x, y, d, 2.5 * d, case.width, case.height, mirror="walls")
    eps = k.pcdd_porosity(x, y, d, 2.5 * d, lam, width=case.width, mirror="walls")
    beta = 3 * np.pi * case.mu_gas * d * eps ** -3.7
    dx, dy = case.width / case.nx, case.height / case.ny
    i = np.clip((x / dx).astype(int), 0, case.nx - 1)
    j = np.clip((y / dy).astype(int), 0, case.ny - 1)
    total, count = np.zeros((case.ny, case.nx)), np.zeros((case.ny, case.nx))
    np.add.at(total, (j, i), beta)
    np.add.at(count, (j, i), 1)
    eps_cell = 1 - count * np.pi * d * d / 4 / (dx * dy)
    return case.cfd_dt * total / (dx * dy * d * case.rho_gas * eps_cell)


def _mean_drag(folder) -> np.ndarray:
    lines = [line for line in (folder / "cfd" / "log.pcddFoam").read_text().splitlines()
             if line.startswith("momentumExchange:")]
    return np.array([_vector(line, "onParticles") for line in lines]).mean(axis=0)


def test_where_both_are_stable_the_schemes_agree(tmp_path):
    drag = {}
    for scheme in ("semi-implicit", "explicit"):
        # the log's momentumExchange line of every step (gas_log_every 1)
        summary = run(load_case(SMOKE, {"drag_coupling": scheme, "gas_log_every": 1}), tmp_path / scheme, echo=_quiet)
        assert summary["status"] == "complete", summary.get("messages")
        drag[scheme] = _mean_drag(tmp_path / scheme)
    assert drag["explicit"][1] > 0
    assert drag["semi-implicit"][1] == pytest.approx(drag["explicit"][1], rel=0.02), drag


@pytest.fixture(scope="module")
def stiff_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("drag_coupling")
    out = {}
    for scheme in ("semi-implicit", "explicit"):
        case = load_case(SMOKE, {**STIFF, "drag_coupling": scheme, "max_courant": 2.0, "gas_log_every": 1})
        out[scheme] = (case, run(case, folder / scheme, echo=_quiet), folder / scheme)
    return out


def test_the_case_is_beyond_the_explicit_limit(stiff_runs):
    numbers = coupling_numbers(stiff_runs["explicit"][0])
    assert np.median(numbers) > 3 and numbers.max() > 8


def test_explicit_coupling_blows_up(stiff_runs):
    _case, summary, _folder = stiff_runs["explicit"]
    assert summary["status"] == "failed"
    assert any("Courant" in m or "not finite" in m or "max_particle_cfl" in m for m in summary.get("messages", [])), \
        summary.get("messages")


def test_semi_implicit_coupling_runs_through_and_balances(stiff_runs):
    _case, summary, folder = stiff_runs["semi-implicit"]
    assert summary["status"] == "complete", summary.get("messages")
    log = folder / "cfd" / "log.pcddFoam"
    balance = read_log_records(log, "massBalance")
    assert len(balance) == 1000
    assert max(abs(r["imbalance"]) / r["inlet"] for r in balance) < 1e-8
    lines = [line for line in log.read_text().splitlines() if line.startswith("momentumExchange:")]
    drag = np.array([_vector(line, "onParticles") for line in lines])
    implicit = np.array([_vector(line, "implicitPart") for line in lines])
    assert np.linalg.norm(drag.sum(axis=0)) > 0
    assert np.linalg.norm(implicit.sum(axis=0)) < 0.05 * np.linalg.norm(drag.sum(axis=0))
    assert np.any(np.linalg.norm(implicit, axis=1) > 0), "the implicit part must be there"
    courant = [float(line.split("max:")[1]) for line in log.read_text().splitlines()
               if line.startswith("Courant Number")]
    assert max(courant) < 0.5
