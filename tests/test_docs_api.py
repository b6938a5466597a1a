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
    (code,) = re.findall(r"```python\n(.*?)```", page, re.S)
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                            timeout=600, env=dict(os.environ, PYTHONPATH=str(paths.ROOT / "scripts")))
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.splitlines()[-4:]  # after the run's progress lines
    assert lines[0] == "complete 200"
    post = json.loads((tmp_path / "runs" / "api-example" / "post" / "summary.json").read_text())
    assert lines[1] == (f"G_s {post['G_s']['mean']:.4g} kg/(m2 s), "
                        f"eps_bar {post['porosity_at_H']['eps_bar']:.4f}")
    step, count, _ = lines[2].split()
    assert int(step) == 4000 and int(count) == 200
    time, mean_eps, shape = lines[3].split(" ", 2)
    assert float(time) == 1e-3 and 0.45 < float(mean_eps) < 1 and shape == "(16, 4, 3)"
    inputs = json.loads((tmp_path / "runs" / "api-example" / "inputs.json").read_text())
    assert inputs["hamaker"] == 0.0 and inputs["end_time"] == 1e-3
