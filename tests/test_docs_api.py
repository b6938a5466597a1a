"""docs/api.md's example runs as it is written: a smoke run from a script,
its statistics, a particle snapshot and a gas field read back; the numbers
it prints are the run's own."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

from liggfoam.base import paths


def test_the_api_page_example_runs_as_written(tmp_path):
    page = (paths.ROOT / "docs" / "api.md").read_text()
    code, opened = re.findall(r"```python\n(.*?)```", page, re.S)
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                            timeout=600, env=dict(os.environ, PYTHONPATH=str(paths.ROOT / "scripts")))
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()[-5:]  # after the run's progress lines
    assert lines[0] == "complete 200"
    post = json.loads((tmp_path / "runs" / "api-example" / "post" / "summary.json").read_text())
    assert lines[1] == (f"G_s {post['G_s']['mean']:.4g} kg/(m2 s), "
                        f"eps_bar {post['porosity_at_H']['eps_bar']:.4f}")
    step, count, mean_vy = lines[2].split()
    assert int(step) == 4000 and int(count) == 200
    assert lines[4] == f"m/s {mean_vy}"  # the series file read with h5py: the same snapshot
    time, mean_eps, shape = lines[3].split(" ", 2)
    assert float(time) == 1e-3 and 0.45 < float(mean_eps) < 1 and shape == "(16, 4, 3)"
    inputs = json.loads((tmp_path / "runs" / "api-example" / "inputs.json").read_text())
    assert inputs["hamaker"] == 0.0 and inputs["end_time"] == 1e-3

    # the second example: the same run opened as data
    result = subprocess.run([sys.executable, "-c", opened], cwd=tmp_path, capture_output=True, text=True,
                            timeout=600, env=dict(os.environ, PYTHONPATH=str(paths.ROOT / "scripts")))
    assert result.returncode == 0, result.stdout + result.stderr
    status, at_h, particles, units = result.stdout.splitlines()
    assert status == "complete 0.0 J"
    from liggfoam.runs import run_outputs
    run_dir = tmp_path / "runs" / "api-example"
    case = run_outputs.load_inputs(run_dir)
    time, folder = run_outputs.field_times(run_dir)[-1]
    row = min(int(case.probe_height / (case.height / case.ny)), case.ny - 1)
    expected = run_outputs.read_cells(folder, case.nx, case.ny).eps[row].mean()
    count, value, unit = at_h.split()
    assert int(count) == len(run_outputs.field_times(run_dir)) and float(value) == float(f"{expected:.6f}") and unit == "Pa"
    step, path = run_outputs.complete_snapshots(run_dir)[-1]
    parts = run_outputs.read_particles(path, case.dem_dt)
    assert particles == f"{len(parts)} {float(parts['vy'].mean()):.6g}"
    assert units == "kg/(m2 s)"
