"""The plug rung's measures (liggfoam verify plug) on series whose answer
is known by construction: the first motion (plug_onset), the peak pressure
drop while the plug rises its own height (plug_breakout, the displacement
the trapezoid integral of its mean velocity), and Janssen's share of the
walls' hold against its closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from liggfoam.analysis.verification import janssen_wall_share, plug_breakout, plug_onset
from liggfoam.inputs.case import RunCase


def test_onset_is_the_first_motion_after_the_ramp_starts():
    t = np.linspace(0.0, 0.1, 1001)
    # a plug that twitches before the ramp (ignored) and moves from 40 ms
    v = np.where(t >= 0.04, 0.1 * (t - 0.04), 0.0)
    v[5] = 1.0
    p_t = np.linspace(0.0, 0.1, 101)
    drop = 100.0 * p_t
    when, at = plug_onset(t, v, p_t, drop, start=0.02, moving=1.025e-3)
    # v = 0.1 (t - 0.04) > 1.025e-3 first at t = 0.0503 (the grid's next row)
    assert when == pytest.approx(0.0503, abs=1e-9)
    assert at == pytest.approx(5.03, rel=1e-9)
    assert all(math.isnan(x) for x in plug_onset(t, 0 * v, p_t, drop, start=0.02, moving=1e-3))


def test_breakout_is_the_peak_before_the_plug_has_risen_its_height():
    t = np.linspace(0.0, 0.2, 2001)
    # at rest to 50 ms, then 20 mm/s: it has risen 1 mm at 100 ms
    v = np.where(t > 0.05, 0.02, 0.0)
    p_t = np.linspace(0.0, 0.2, 201)
    # the drop climbs to 3 at 80 ms, falls, then soars at 150 ms (the
    # plug pinned at the riser's top): the later peak is not the breakout
    drop = np.interp(p_t, [0.0, 0.08, 0.12, 0.15, 0.2], [0.0, 3.0, 1.0, 1.0, 20.0])
    when, peak, risen = plug_breakout(t, v, p_t, drop, start=0.02, plug_height=1e-3)
    assert risen == pytest.approx(0.1, abs=2e-4)
    assert when == pytest.approx(0.08, abs=1e-9) and peak == pytest.approx(3.0, rel=1e-12)
    # a plug that never rises its height: the window is the whole run
    when, peak, risen = plug_breakout(t, v, p_t, drop, start=0.02, plug_height=1.0)
    assert risen == pytest.approx(0.2) and peak == pytest.approx(20.0)


def test_janssen_share_is_its_closed_form():
    case = RunCase(width=2.5e-3, friction=0.3)
    h = 3e-3
    k = (1 - math.sin(math.atan(0.3))) / (1 + math.sin(math.atan(0.3)))
    a = 2 * 0.3 * k * h / 2.5e-3
    assert janssen_wall_share(case, h) == pytest.approx(1 - (1 - math.exp(-a)) / a, rel=1e-12)
    # a short plug's walls carry a/2 of it, a tall one's nearly all of it
    assert janssen_wall_share(case, 1e-6) == pytest.approx(a * 1e-6 / h / 2, rel=1e-3)
    assert janssen_wall_share(case, 1.0) > 0.99
