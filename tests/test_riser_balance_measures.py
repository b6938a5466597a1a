"""The riser balance's pressure drop (liggfoam verify riser-momentum): every
gas step's from pcddFoam's log (base.foam_io.read_step_log_records), and its
standard error from block means, on inputs whose answer is known by
construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from liggfoam.analysis.verification import block_standard_error
from liggfoam.base.foam_io import GAS_STEPS, read_gas_steps, read_step_log_records


def test_every_step_is_read_with_its_time(tmp_path):
    log = tmp_path / "log.pcddFoam"
    lines = ["Starting time loop", ""]
    for k in range(1, 6):
        lines += [f"Time = {k * 2e-6:g}", "", "DICPCG: Solving for p",
                  f"massBalance: inlet = 1e-07 outlet = 1e-07 imbalance = 0 [m3/s] pressureDrop = {100.0 + k} [Pa]"]
    log.write_text("\n".join(lines) + "\n")
    times, records = read_step_log_records(log, "massBalance")["massBalance"]
    drops = np.array([rec["pressureDrop"] for rec in records])
    np.testing.assert_allclose(times, 2e-6 * np.arange(1, 6), rtol=1e-12)
    np.testing.assert_array_equal(drops, 100.0 + np.arange(1, 6))
    assert read_step_log_records(tmp_path / "none", "massBalance")["massBalance"][0].size == 0


def test_a_run_continued_after_the_table_came_in_reads_its_log_before_it(tmp_path):
    """A run whose log showed every step (made before pcddFoam's table of
    gas steps) and that was continued since: the steps before the table's
    first come from the log, the rest from the table (the later row of a
    repeated time)."""
    lines = ["Starting time loop", ""]
    for k in range(1, 5):
        lines += [f"Time = {k * 2e-6:g}", "", f"massBalance: inlet = 1e-07 outlet = 1e-07 imbalance = 0 "
                  f"[m3/s] pressureDrop = {100.0 + k} [Pa]"]
    (tmp_path / "log.pcddFoam").write_text("\n".join(lines) + "\n")
    (tmp_path / GAS_STEPS).parent.mkdir()
    rows = ["time,pressure_drop,inlet,outlet,imbalance,mapping_source,courant_max"]
    rows += [f"{k * 2e-6!r},{200.0 + k!r},1e-07,1e-07,0,0,0.1" for k in (3, 4, 5, 6, 6)]
    rows[-1] = rows[-1].replace("206.0", "216.0")
    (tmp_path / GAS_STEPS).write_text("\n".join(rows) + "\n")
    steps = read_gas_steps(tmp_path)
    np.testing.assert_allclose(steps["time"], 2e-6 * np.arange(1, 7), rtol=1e-12)
    np.testing.assert_array_equal(steps["pressure_drop"], [101.0, 102.0, 203.0, 204.0, 205.0, 216.0])
    assert np.isnan(steps["courant_max"][:2]).all() and (steps["courant_max"][2:] == 0.1).all()


def test_the_block_error_is_the_spread_of_the_block_means():
    # ten blocks of 50 values, each block constant: the error is the block
    # means' standard deviation over sqrt(10), whatever the blocks' length
    means = np.array([1.0, 3.0, 2.0, 5.0, 4.0, 2.0, 3.0, 1.0, 4.0, 5.0])
    values = np.repeat(means, 50)
    assert block_standard_error(values) == pytest.approx(np.std(means, ddof=1) / math.sqrt(10), rel=1e-12)
    assert math.isnan(block_standard_error(np.ones(15)))
