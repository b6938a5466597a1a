"""Post-processing (scripts/liggfoam/post.py) on synthetic data with known
answers: planted clusters and slugs found exactly, a known G_s series gives
its mean, a synthetic porosity history gives its radial profile and eps_bar,
a velocity sample with a known downward share gives that share."""

from __future__ import annotations

import math

import numpy as np
import pytest

from liggfoam.models import kernels
from liggfoam.analysis import post

D, L, NX, NY = 2.5e-3, 40e-3, 10, 160
DX, DY = D / NX, L / NY


def _field():
    return np.full((NY, NX), 0.97)


def test_planted_clusters_and_slug_are_found_exactly():
    eps = _field()
    eps[10:13, 1:3] = 0.6          # cluster A: 3 rows x 2 columns, lower half
    eps[100, 8] = 0.84             # cluster B: one cell just under the threshold, upper half
    eps[101, 9] = 0.5              # touches B only at a corner: a cluster of its own
    eps[50:52, 0:7] = 0.5          # 7 columns = 1.75 mm > 2/3 D: a slug
    eps[70, 2:8] = 0.7             # 6 columns = 1.5 mm < 2/3 D: not a slug
    eps[120, 5] = 0.85             # exactly at the threshold: not dense
    found = post.find_clusters(eps, DX, DY)
    by_row = {c["row_min"]: c for c in found}
    assert sorted(by_row) == [10, 50, 70, 100, 101]
    assert by_row[10]["cells"] == 6 and by_row[10]["width"] == pytest.approx(2 * DX)
    assert by_row[10]["height"] == pytest.approx(3 * DY)
    assert by_row[10]["x_centroid"] == pytest.approx(2 * DX) and by_row[10]["y_centroid"] == pytest.approx(11.5 * DY)
    assert by_row[50]["cells"] == 14 and by_row[50]["slug"]
    assert by_row[70]["cells"] == 6 and not by_row[70]["slug"]
    assert by_row[100]["cells"] == 1 and by_row[101]["cells"] == 1
    assert [c["slug"] for c in found].count(True) == 1
    census = post.cluster_census(found, L)
    assert census == {"clusters": 5, "slugs": 1, "dense_cells": 28, "clusters_lower": 3, "clusters_upper": 2,
                      "mean_cluster_cells": pytest.approx(28 / 5), "largest_cluster_cells": 14}


def test_a_slug_across_the_whole_width_and_an_empty_field():
    eps = _field()
    eps[30:40, :] = 0.5
    found = post.find_clusters(eps, DX, DY)
    assert len(found) == 1 and found[0]["slug"] and found[0]["width"] == pytest.approx(D)
    assert post.find_clusters(_field(), DX, DY) == []
    assert post.cluster_census([], L)["clusters"] == 0


def test_the_feed_layer_is_not_a_slug():
    eps = _field()
    eps[0, :] = 0.6                 # the feed zone row, full of fed particles at rest
    eps[1, 2:9] = 0.8               # dense above it and connected: still the feed layer
    eps[3:5, 0:8] = 0.7             # a slug clear of the feed zone
    clusters, layer = post.split_feed_layer(post.find_clusters(eps, DX, DY), feed_rows=1)
    assert layer == 17
    assert len(clusters) == 1 and clusters[0]["slug"] and clusters[0]["row_min"] == 3


def test_synchronisation_of_the_two_halves():
    lower = np.array([0, 2, 4, 2, 0, 3, 5, 1])
    assert post.synchronisation(lower, lower + 1) == pytest.approx(1.0)
    assert post.synchronisation(lower, 10 - lower) == pytest.approx(-1.0)
    assert post.synchronisation(lower, np.ones(8)) is None       # constant: undefined
    assert post.synchronisation([1, 2], [2, 3]) is None           # too few times


def test_known_flux_series_gives_its_mean():
    # G_s = 10 + 40 t in 10 ms windows to 0.625 s (the last one 5 ms long):
    # the length-weighted mean of window means over t > 0.2 s is the mean
    # of the line over [0.2, 0.625], 10 + 40 * 0.4125 = 26.5.
    edges = np.append(np.arange(0.0, 0.62, 0.01), 0.625)
    start, end = edges[:-1], edges[1:]
    g_s = 10 + 40 * (start + end) / 2
    assert post.flux_mean(start, end, g_s, 0.2) == pytest.approx(26.5, rel=1e-12)
    # the first 0.2 s (other values) are left out
    g_s[start < 0.2] = 1e6
    assert post.flux_mean(start, end, g_s, 0.2) == pytest.approx(26.5, rel=1e-12)
    assert math.isnan(post.flux_mean(start, end, g_s, 1.0))


def test_averaging_interval_rule():
    assert post.averaging_start(0.625)[0] == 0.2 and "the study's averaging" in post.averaging_start(0.625)[1]
    assert post.averaging_start(0.3)[0] == 0.2          # 0.1 s past 0.2 s: the study's interval
    start, rule = post.averaging_start(0.24)            # too little past 0.2 s: second half
    assert start == pytest.approx(0.12) and "second half" in rule
    start, rule = post.averaging_start(0.1)
    assert start == pytest.approx(0.05) and "second half" in rule


def test_synthetic_porosity_history_gives_profile_and_eps_bar():
    r = np.linspace(-0.95, 0.95, 20)
    profile = kernels.radial_porosity(r, 0.9)            # a core-annulus profile
    times = np.arange(1, 1001) * 1e-3                     # to 1 s
    rng = np.random.default_rng(7)
    wobble = rng.normal(0, 0.02, (times.size, 1)) * np.sin(np.pi * r)[None, :]
    rows = profile[None, :] + wobble - wobble[times >= 0.2].mean(axis=0)  # zero mean after 0.2 s
    rows[times < 0.2] = 0.5                                # start-up: must be left out
    result = post.radial_profile(rows, r, times, 0.2)
    assert result["samples"] == int((times >= 0.2 - 1e-12).sum())
    np.testing.assert_allclose(result["eps"], profile, rtol=0, atol=1e-12)
    assert result["eps_bar"] == pytest.approx(profile.mean(), abs=1e-12)
    np.testing.assert_allclose(result["correlation"], kernels.radial_porosity(r, profile.mean()), atol=1e-15)
    assert post.probe_columns(r) == [0, 9, 10, 19]
    with pytest.raises(ValueError, match="no probe bin"):
        post.probe_columns(np.linspace(-0.9, 0.9, 10), wanted=(1.2,))  # outside the bins


def test_velocity_sample_with_known_downward_share():
    rng = np.random.default_rng(3)
    n_below, n_down = 1000, 237
    y = np.concatenate([rng.uniform(0, 0.0099, n_below), rng.uniform(0.0101, 0.04, 500)])
    vy = np.concatenate([-rng.uniform(0.01, 0.5, n_down), rng.uniform(0.0, 0.5, n_below - n_down),
                         -np.ones(500)])                  # above y = 0.01 m: all down, left out
    mass = 7.67e-11
    volume = D * 0.01 * 54e-6
    stats = post.downward_statistics(y, vy, mass, 0.01, volume)
    assert stats["particles"] == n_below
    assert stats["fraction_down"] == pytest.approx(n_down / n_below, abs=0)
    assert stats["downward_flux"] == pytest.approx(mass * -vy[:n_down].sum() / volume, rel=1e-12)
    assert stats["net_flux"] == pytest.approx(mass * vy[:n_below].sum() / volume, rel=1e-12)
