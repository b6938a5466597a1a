"""The DPMFoam peer of the benchmarks (scripts/liggfoam/dpmfoam_case.py):
its Hertzian contact matched to the LIGGGHTS linear one (contact time at the
reference speed, restitution; checked by integrating the collision and
against the closed-form Hertz time), and the case generated from a liggfoam
case runs in Debian's DPMFoam with every particle injected."""

from __future__ import annotations

import math
import re

import pytest

from liggfoam.models import contact, hertz_contact
from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.bench.dpmfoam_case import dpm_parameters, run_dpmfoam, write_dpm_case

MASS = contact.sphere_mass(54e-6, 930.0)
RADIUS_EFF = 54e-6 / 4


def test_damping_gives_the_restitution_at_any_speed():
    alpha = hertz_contact.alpha_for_restitution(0.9)
    estar = 1.5e6
    for speed in (0.01, 0.1, 1.0, 3.0):
        _, e = hertz_contact.hertz_collision(estar, alpha, MASS / 2, RADIUS_EFF, speed)
        assert e == pytest.approx(0.9, abs=1e-6)
    assert hertz_contact.hertz_collision(estar, 0.0, MASS / 2, RADIUS_EFF, 1.0)[1] == pytest.approx(1.0, abs=1e-6)


def test_contact_time_matches_the_linear_contact_at_the_reference_speed():
    t_linear = contact.contact_time(10.0, MASS / 2)
    estar = hertz_contact.estar_for_contact_time(t_linear, MASS / 2, RADIUS_EFF, 1.0)
    t_hertz, _ = hertz_contact.hertz_collision(estar, 0.0, MASS / 2, RADIUS_EFF, 1.0)
    assert t_hertz == pytest.approx(t_linear, rel=1e-3)
    # Hertz: t_c ~ v^(-1/5)
    t_slow, _ = hertz_contact.hertz_collision(estar, 0.0, MASS / 2, RADIUS_EFF, 0.1)
    assert t_slow / t_hertz == pytest.approx(10**0.2, rel=1e-3)
    assert hertz_contact.youngs_modulus(estar, 0.35) == pytest.approx(2 * (1 - 0.35**2) * estar)


def test_generated_case_runs_in_dpmfoam(tmp_path):
    case = load_case(paths.CASES / "smoke", {"end_time": 2e-4})
    params = dpm_parameters(case)
    assert params.collision_resolution_steps == round(contact.contact_time(10.0, MASS / 2) / case.dem_dt)
    folder = write_dpm_case(tmp_path / "dpm", case)
    log = run_dpmfoam(folder).read_text()
    assert re.search(r"parcels added\s+= 200\b", log)
    counts = [int(n) for n in re.findall(r"Current number of parcels\s+= (\d+)", log)]
    assert len(counts) == 100 and all(0 < n <= 200 for n in counts)
    assert "Solving 2-D cloud kinematicCloud" in log
    momentum = re.findall(r"\n\s+Linear momentum\s+= \((\S+) (\S+) (\S+)\)", log)
    assert float(momentum[-1][1]) > 0, "the gas (3 m/s) carries the particles up"
    assert math.isfinite(float(momentum[-1][0]))
