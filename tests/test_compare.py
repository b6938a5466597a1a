"""`liggfoam compare` on two smoke runs of different seeds: the table (CSV
and Markdown) holds each run's numbers as its own post/summary.json gives
them and names the input that differs; the four figures are drawn (not
blank); a folder that is not post-processed, and a comparison already in
the output folder, are refused with exit status 2 and the reason."""

from __future__ import annotations

import csv
import json
import subprocess

import matplotlib.image
import numpy as np
import pytest

from liggfoam.base import paths

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"


def _liggfoam(*args, timeout=300):
    return subprocess.run([str(LIGGFOAM), *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    runs = []
    for seed in (1, 2):
        out = root / f"seed{seed}"
        run = _liggfoam("run", paths.CASES / "smoke", "--out", out, "--set", f"seed={seed}")
        assert run.returncode == 0, run.stdout + run.stderr
        post = _liggfoam("post", out)
        assert post.returncode == 0, post.stdout + post.stderr
        runs.append(out)
    return root, runs


def test_the_table_holds_each_runs_numbers(two_runs):
    root, runs = two_runs
    result = _liggfoam("compare", *runs, "--out", root / "cmp")
    assert result.returncode == 0, result.stdout + result.stderr
    rows = list(csv.DictReader(open(root / "cmp" / "compare.csv")))
    assert [r["run"] for r in rows] == ["seed1", "seed2"]
    for row, run in zip(rows, runs):
        post = json.loads((run / "post" / "summary.json").read_text())
        assert row["seed"] == run.name[-1]
        for column, want in (("G_s_mean", post["G_s"]["mean"]), ("eps_bar", post["porosity_at_H"]["eps_bar"]),
                             ("mean_clusters", post["clusters"]["mean_clusters"]),
                             ("eps_r-0.95", post["porosity_at_H"]["probes"]["r=-0.95"]["mean"])):
            if want is None:
                assert row[column] == "", column
            else:
                assert float(row[column]) == pytest.approx(want, rel=1e-9), column
    assert float(rows[0]["eps_bar"]) != float(rows[1]["eps_bar"]), "two seeds should differ"
    text = (root / "cmp" / "compare.md").read_text()
    assert "| seed1 | 1 |" in text and "| seed2 | 2 |" in text


def test_the_figures_are_drawn(two_runs):
    root, runs = two_runs
    out = root / "figures"
    assert _liggfoam("compare", *runs, "--out", out).returncode == 0
    for name in ("gs.png", "radial_profile.png", "probes.png", "velocity.png"):
        image = matplotlib.image.imread(out / name)[..., :3]
        # more than the axes: several colours, and lines in each run's own
        # (C0 blue, C1 orange; antialiased, so told apart by their hue)
        assert np.unique(image.reshape(-1, 3), axis=0).shape[0] > 20, name
        r, g, b = image[..., 0], image[..., 1], image[..., 2]
        blue = np.count_nonzero((b > r + 0.25) & (b > g + 0.05))
        orange = np.count_nonzero((r > b + 0.4) & (r > g + 0.2))
        assert blue > 50 and orange > 50, (name, blue, orange)


def test_a_run_without_post_is_refused(two_runs, tmp_path):
    root, runs = two_runs
    bare = tmp_path / "bare"
    bare.mkdir()
    (bare / "inputs.json").write_text((runs[0] / "inputs.json").read_text())
    result = _liggfoam("compare", runs[0], bare, "--out", tmp_path / "cmp")
    assert result.returncode == 2
    assert "not post-processed" in result.stderr and "liggfoam post" in result.stderr
    assert not (tmp_path / "cmp").exists(), "nothing may be written before the error"


def test_an_existing_comparison_is_not_overwritten(two_runs):
    root, runs = two_runs
    out = root / "twice"
    assert _liggfoam("compare", *runs, "--out", out).returncode == 0
    again = _liggfoam("compare", *runs, "--out", out)
    assert again.returncode == 2 and "--force" in again.stderr
    assert _liggfoam("compare", *runs, "--out", out, "--force").returncode == 0


def test_a_kept_runs_tables_compare_as_the_run(two_runs):
    # tools/keep_run_tables.sh keeps a record's runs without their fields: the
    # table and figures drawn from the kept copy are the run's own.
    root, runs = two_runs
    kept = root / "kept" / runs[0].name
    result = subprocess.run([str(paths.ROOT / "tools" / "keep_run_tables.sh"), str(runs[0]), str(kept)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    for folders, out in (((runs[0], runs[1]), root / "cmp_run"), ((kept, runs[1]), root / "cmp_kept")):
        result = _liggfoam("compare", *folders, "--out", out)
        assert result.returncode == 0, result.stdout + result.stderr
    assert (root / "cmp_kept" / "compare.csv").read_text() == (root / "cmp_run" / "compare.csv").read_text()
    assert not (kept / "dem").exists() and not (kept / "cfd").exists()
