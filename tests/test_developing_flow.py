"""Where an open riser's solids stop accelerating (post's `developing`),
on profiles whose answer is known by construction: solids that approach
their outlet velocity as V (1 - exp(-y / L)) reach a share s of it at
y = -L ln(1 - s); above the 95 % height the pressure falls linearly at a
chosen gradient and the weight above at a chosen weight per volume."""

from __future__ import annotations

import math

import numpy as np
import pytest

from liggfoam.analysis.developing import OUTLET_SHARE, developing_flow, height_reached

HEIGHT, ROWS = 0.16, 640
V, L = 1.8, 0.004          # m/s, m: the solids' velocity scale and acceleration length
GRADIENT, WEIGHT = 1342.0, 1150.0  # Pa/m above the developed height
DY = HEIGHT / ROWS


def profiles():
    y = (np.arange(ROWS) + 0.5) * DY
    vy = V * (1.0 - np.exp(-y / L))
    developed = -L * math.log(0.05)
    # below the developed height an extra drop (the acceleration), linear above it
    p = GRADIENT * (HEIGHT - y) + 300.0 * np.exp(-y / L) * (y < developed)
    p = np.where(y < developed, p, GRADIENT * (HEIGHT - y))
    weight = WEIGHT * (HEIGHT - y) + 20.0 * (y < developed)
    flux = np.full(ROWS, 199.0)
    return y, vy, p, weight, flux


def test_the_heights_follow_the_exponential_approach():
    y, vy, p, weight, flux = profiles()
    result = developing_flow(y, vy, p, weight, flux, HEIGHT)
    top = y >= (1 - OUTLET_SHARE) * HEIGHT
    outlet = float(np.mean(vy[top]))
    assert result["solids_outlet_vy_m_s"] == pytest.approx(outlet, rel=1e-12)
    for share in (0.9, 0.95):
        # the level is a share of the outlet's mean (V to 1e-15 here): the
        # exponential's own height, within the chord's error over one row
        expected = -L * math.log(1.0 - share * outlet / V)
        assert result[f"height_{round(100 * share)}_percent_m"] == pytest.approx(expected, abs=0.05 * DY)
        assert result[f"height_{round(100 * share)}_percent_of_riser"] == pytest.approx(expected / HEIGHT, abs=DY)
    assert result["solids_outlet_flux_kg_m2s"] == pytest.approx(199.0, rel=1e-12)
    assert result["solids_momentum_flux_out_Pa"] == pytest.approx(199.0 * outlet, rel=1e-12)


def test_the_developed_gradient_is_the_linear_part():
    y, vy, p, weight, flux = profiles()
    result = developing_flow(y, vy, p, weight, flux, HEIGHT)
    assert result["developed_pressure_gradient_Pa_m"] == pytest.approx(GRADIENT, rel=1e-9)
    assert result["developed_weight_per_volume_Pa_m"] == pytest.approx(WEIGHT, rel=1e-9)
    assert result["developed_gradient_over_weight"] == pytest.approx(GRADIENT / WEIGHT, rel=1e-9)
    assert result["developed_rows"] == int(np.sum(y >= result["height_95_percent_m"]))
    # the drop beyond the gradient: the first row's extra 300 exp(-y0 / L)
    extra = 300.0 * math.exp(-y[0] / L)
    assert result["pressure_drop_Pa"] == pytest.approx(GRADIENT * (y[-1] - y[0]) + extra, rel=1e-12)
    assert result["pressure_drop_beyond_developed_gradient_Pa"] == pytest.approx(extra, rel=1e-6)


def test_solids_still_accelerating_at_the_top_have_no_developed_part():
    # a 4 cm riser whose solids approach their velocity over 2 cm: the 95 %
    # height is in the upper half (they still accelerate at the outlet)
    y = (np.arange(160) + 0.5) * 0.04 / 160
    vy = V * (1.0 - np.exp(-y / 0.02))
    result = developing_flow(y, vy, 400.0 * (0.04 - y), 50.0 * (0.04 - y), np.ones(160), 0.04)
    assert result["developed_pressure_gradient_Pa_m"] is None
    assert result["pressure_drop_beyond_developed_gradient_Pa"] is None
    assert 0.5 * 0.04 < result["height_95_percent_m"] < 0.04


def test_the_height_is_the_last_crossing_from_below():
    y = np.arange(6.0)
    # dips below the level after a first crossing: the lasting crossing counts
    assert height_reached(y, np.array([0.0, 1.0, 0.5, 0.8, 1.0, 1.0]), 0.9) == pytest.approx(3.5)
    assert height_reached(y, np.ones(6), 0.9) == 0.0
    assert math.isnan(height_reached(y, np.array([0.0, 1, 1, 1, 1, 0.5]), 0.9))
    assert math.isnan(height_reached(y, np.full(6, np.nan), 0.9))
    # rows no particle visited are skipped
    assert height_reached(y, np.array([0.0, np.nan, 0.8, 1.0, np.nan, 1.0]), 0.9) == pytest.approx(2.5)


def test_the_gradients_standard_error_is_the_spread_of_the_writes():
    # writes whose developed part falls at GRADIENT + a known offset each:
    # their mean is the mean profile's gradient, the error their std / sqrt(n)
    y, vy, p, weight, flux = profiles()
    offsets = np.array([-300.0, 100.0, 250.0, -50.0])
    samples = np.array([p - k * (y - y[0]) for k in offsets])
    result = developing_flow(y, vy, samples.mean(axis=0), weight, flux, HEIGHT, samples)
    assert result["pressure_samples"] == 4
    assert result["developed_pressure_gradient_Pa_m"] == pytest.approx(GRADIENT + offsets.mean(), rel=1e-9)
    assert result["developed_gradient_standard_error_Pa_m"] == pytest.approx(
        np.std(offsets, ddof=1) / 2.0, rel=1e-9)
    assert developing_flow(y, vy, p, weight, flux, HEIGHT)["developed_gradient_standard_error_Pa_m"] is None
