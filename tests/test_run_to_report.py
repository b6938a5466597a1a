"""The smoke case end to end through the command line: `liggfoam run`, then
`liggfoam report`. Every output file present and non-empty, the VTK files
readable with the particle and cell counts of the run, the porosity probes
equal to the reference PAF of the dumped particles, pictures not blank, and
the summary's numbers finite and physically bounded."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import matplotlib.image
import meshio
import numpy as np
import pytest

from liggfoam.models import kernels
from liggfoam.base import paths
from liggfoam.runs import run_outputs

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"


@pytest.fixture(scope="module")
def reported_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("e2e") / "smoke"
    run = subprocess.run([str(LIGGFOAM), "run", str(paths.CASES / "smoke"), "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    report = subprocess.run([str(LIGGFOAM), "report", str(out)], capture_output=True, text=True, timeout=300)
    return out, run, report


@pytest.fixture(scope="module")
def text_run(tmp_path_factory):
    """The same run with dump_format "text": LIGGGHTS's text snapshots and the
    VTK files (a run is deterministic: its particles are the default run's)."""
    out = tmp_path_factory.mktemp("e2e") / "smoke_text"
    run = subprocess.run([str(LIGGFOAM), "run", str(paths.CASES / "smoke"), "--out", str(out),
                          "--set", "dump_format=text"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return out


def test_both_commands_exit_zero(reported_run):
    out, run, report = reported_run
    assert run.returncode == 0, run.stdout + run.stderr
    assert report.returncode == 0, report.stdout + report.stderr
    assert f"report: {out / 'report.html'}" in report.stdout
    # not a terminal: plain progress lines, no carriage returns
    assert "\r" not in run.stdout and "complete: DEM exit 0, CFD exit 0" in run.stdout


def test_every_output_file_is_there(reported_run):
    out, _, _ = reported_run
    expected = ["inputs.json", "summary.json", "report.html", "dem/in.liggghts", "dem/log.liggghts",
                "dem/outlet_flux.csv", "dem/outlet_removed.csv", "cfd/log.pcddFoam",
                "cfd/postProcessing/porosityProbes.csv", "series.h5", "series.xdmf"]
    expected += [f"post/{n}" for n in ("summary.json", "gs.csv", "radial_profile.csv", "probes.csv",
                                       "velocity_histogram.csv", "clusters.csv", "cluster_list.csv",
                                       "gs.png", "radial_profile.png", "probes.png", "velocity.png",
                                       "clusters.png", "cluster_sizes.png", "inventory.png", "inventory.csv",
                                       "snapshots.png", "axial_profile.csv", "solids_map.csv",
                                       "axial_profile.png", "solids_map.png")]
    for name in expected:
        assert (out / name).is_file(), name
        assert (out / name).stat().st_size > 0 or name == "post/cluster_list.csv", name
    # every particle snapshot and gas write (smoke: 11 and 4) and the gas at
    # t = 0 in the series file; the text snapshots gone, no VTK files
    from liggfoam.runs import series_file
    case = run_outputs.load_inputs(out)
    snaps = series_file.stored_snapshots(out)
    assert [s for s, _ in snaps] == list(range(0, case.dem_steps + 1, case.dump_every))
    assert run_outputs.snapshot_files(out) == [] and not (out / "vtk").exists()
    gas_times = run_outputs.field_times(out)
    assert len(gas_times) == round(case.end_time / case.cfd_dt) // case.cfd_write_every
    np.testing.assert_array_equal(series_file.stored_gas_times(out), [0.0] + [t for t, _ in gas_times])
    assert (out / "cfd" / "case.foam").is_file()  # ParaView's OpenFOAM reader
    html = (out / "report.html").read_text()
    for img in ("gs.png", "snapshots.png", "radial_profile.png"):
        assert f'src="post/{img}"' in html


def test_every_text_output_is_there(text_run):
    """dump_format "text": a text snapshot and a VTK file per snapshot, a VTK
    file per gas write and at t = 0, no series file."""
    out = text_run
    case = run_outputs.load_inputs(out)
    snaps = run_outputs.snapshot_files(out)
    assert len(snaps) == case.dem_steps // case.dump_every + 1
    assert len(list((out / "vtk").glob("particles_*.vtu"))) == len(snaps)
    assert len(list((out / "vtk").glob("gas_*.vtu"))) == len(run_outputs.field_times(out)) + 1
    assert (out / "vtk" / "particles.pvd").is_file() and (out / "vtk" / "gas.pvd").is_file()
    assert not (out / "series.h5").exists()


def test_vtk_files_hold_the_run(text_run):
    out = text_run
    case = run_outputs.load_inputs(out)
    step, path = run_outputs.snapshot_files(out)[-1]
    parts = run_outputs.read_particles(path, case.dem_dt)
    mesh = meshio.read(out / "vtk" / f"particles_{step}.vtu")
    assert len(mesh.points) == len(parts)
    np.testing.assert_array_equal(mesh.point_data["eps_i"], parts["eps"])
    np.testing.assert_array_equal(mesh.points[:, 1], parts["y"])
    time, folder = run_outputs.field_times(out)[-1]
    gas = meshio.read(out / "vtk" / f"gas_{folder.name}.vtu")
    assert gas.cells_dict["quad"].shape == (case.nx * case.ny, 4)
    cells = run_outputs.read_cells(folder, case.nx, case.ny)
    np.testing.assert_array_equal(gas.cell_data["eps"][0], cells.eps.ravel())
    # the quads are the cells: the centre of quad i + nx j is the cell centre;
    # both at the slab's mid-plane, where LIGGGHTS holds the particles' centres
    # and inside the gas mesh of cfd/case.foam (z from 0 to d_p)
    np.testing.assert_array_equal(mesh.points[:, 2], case.diameter / 2)
    np.testing.assert_array_equal(gas.points[:, 2], case.diameter / 2)
    centre = gas.points[gas.cells_dict["quad"]].mean(axis=1)
    j, i = np.divmod(np.arange(case.nx * case.ny), case.nx)
    np.testing.assert_allclose(centre[:, 0], (i + 0.5) * case.width / case.nx, atol=1e-15)
    np.testing.assert_allclose(centre[:, 1], (j + 0.5) * case.height / case.ny, atol=1e-15)


def test_vtk_files_name_their_fields_and_units_from_t_0(text_run):
    import pyvista as pv
    from liggfoam.models import kernels
    out = text_run
    case = run_outputs.load_inputs(out)
    pvd = (out / "vtk" / "gas.pvd").read_text()
    assert '<DataSet timestep="0" part="0" file="gas_0.vtu"/>' in pvd
    start = pv.read(out / "vtk" / "gas_0.vtu")
    assert set(start.cell_data.keys()) == {"eps", "eps2D", "U", "p", "p_kinematic", "Fp"}
    fields = json.loads((out / "vtk" / "fields.json").read_text())["units and meaning of every array"]
    assert set(fields["gas_TIME.vtu"]) == set(start.cell_data.keys())
    assert fields["gas_TIME.vtu"]["p"][0] == "Pa" and "interstitial" in fields["gas_TIME.vtu"]["U"][1]
    # t = 0: the porosity of the initial packing, as pcddFoam computes it at the first exchange
    x, y = case.initial_packing()
    solid = kernels.paf_solid_fraction(x, y, case.diameter / 2, np.linspace(0, case.width, case.nx + 1),
                                       np.linspace(0, case.height, case.ny + 1)).T.ravel()
    np.testing.assert_allclose(start.cell_data["eps2D"], 1 - solid, rtol=0, atol=1e-14)
    time, folder = run_outputs.field_times(out)[-1]
    gas = pv.read(out / "vtk" / f"gas_{folder.name}.vtu")
    cells = run_outputs.read_cells(folder, case.nx, case.ny)
    np.testing.assert_allclose(gas.cell_data["p"], case.rho_gas * cells.p.ravel(), rtol=1e-15)
    np.testing.assert_array_equal(gas.cell_data["eps2D"], cells.eps2d.ravel())
    np.testing.assert_array_equal(gas.cell_data["Fp"], cells.fp.reshape(-1, 3))
    step, path = run_outputs.snapshot_files(out)[-1]
    particles = pv.read(out / "vtk" / f"particles_{step}.vtu")
    assert set(particles.point_data.keys()) == {"id", "velocity", "radius", "eps_i", "drag"}
    assert set(fields["particles_STEP.vtu"]) == set(particles.point_data.keys())
    assert meshio.read(out / "vtk" / "gas_0.vtu").cell_data["p"][0].shape == (case.nx * case.ny,)
    # the VTK file names what LIGGGHTS's dump calls f_drag[1..3], with the same values
    parts = run_outputs.read_particles(path, case.dem_dt)
    np.testing.assert_array_equal(particles.point_data["eps_i"], parts["eps"])
    assert len(np.unique(parts["eps"])) > len(parts) // 2  # a value per particle


def test_probes_equal_the_reference_paf_of_the_dumped_particles(reported_run):
    # pcddFoam's probe row at a dump time against liggfoam.models.kernels' PAF of the
    # particles LIGGGHTS dumped at that step (10 significant digits): 1e-8.
    out, _, _ = reported_run
    case = run_outputs.load_inputs(out)
    times, r, rows = run_outputs.probe_series(out)
    edges_x = np.linspace(0, case.width, len(r) + 1)
    window = case.height / case.ny
    edges_y = np.array([case.probe_height - window / 2, case.probe_height + window / 2])
    checked = 0
    for step, path in run_outputs.complete_snapshots(out)[1:]:
        k = np.flatnonzero(np.isclose(times, step * case.dem_dt, rtol=0, atol=1e-12))
        if not k.size:
            continue
        parts = run_outputs.read_particles(path, case.dem_dt)
        solid = kernels.paf_solid_fraction(parts["x"], parts["y"], parts["radius"], edges_x, edges_y)[:, 0]
        np.testing.assert_allclose(rows[k[0]], kernels.eps3d_from_eps2d(1 - solid, 0.0), rtol=0, atol=1e-8)
        checked += 1
    assert checked >= 5


def test_pictures_are_not_blank(reported_run):
    out, _, _ = reported_run
    pngs = sorted((out / "post").glob("*.png"))
    assert len(pngs) == 10
    html = (out / "report.html").read_text()
    for png in pngs:
        assert png.with_suffix(".svg").stat().st_size > 1000, png.name   # for a paper
        assert f'src="post/{png.name}"' in html and "<figcaption><b>" + png.name in html
        image = matplotlib.image.imread(png)[..., :3]
        colours = np.unique((image.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
        assert image.std() > 0.05, png.name           # not a flat picture
        assert len(colours) > 20, png.name            # lines, text, colour maps
        dark = (image.mean(axis=2) < 0.5).mean()
        assert 0.002 < dark < 0.6, png.name           # something drawn, not all black


def test_the_axial_profile_holds_the_particles_and_the_pressure(reported_run):
    # The weight line at the bottom row is every particle's weight per cross-section
    # (time mean over the averaged snapshots, all 200 particles in the riser).
    out, _, _ = reported_run
    case = run_outputs.load_inputs(out)
    profile = run_outputs.read_columns(out / "post" / "axial_profile.csv")
    assert profile["y_m"].size == case.ny
    weight = 200 * case.density * math.pi * case.diameter ** 3 / 6 * case.gravity / (case.width * case.diameter)
    assert 0.8 * weight < profile["weight_above_Pa"][0] <= weight * (1 + 1e-12)
    assert np.all(np.diff(profile["weight_above_Pa"]) <= 1e-12)      # less above each higher row
    assert profile["p_Pa"][0] > profile["p_Pa"][-1] > -1.0             # the gas's pressure falls upwards
    # the rows' solids flux is the particles' momentum per slab volume, row by row
    t_from = json.loads((out / "post" / "summary.json").read_text())["averaging"]["from"]
    momentum, snaps = 0.0, 0
    for step, path in run_outputs.complete_snapshots(out):
        if step * case.dem_dt >= t_from - 1e-12:
            parts = run_outputs.read_particles(path, case.dem_dt)
            momentum += float(np.sum(case.density * math.pi * (2 * parts["radius"]) ** 3 / 6 * parts["vy"]))
            snaps += 1
    assert profile["solids_flux_kg_m2s"].mean() == pytest.approx(
        momentum / snaps / (case.width * case.height * case.diameter), rel=1e-9)
    # the developing flow is read off the same rows: the outlet velocity is
    # the top tenth's mean, the 90 % height a row centre's chord of it
    developing = json.loads((out / "post" / "summary.json").read_text())["developing"]
    top = profile["y_m"] >= 0.9 * case.height
    assert developing["solids_outlet_vy_m_s"] == pytest.approx(np.nanmean(profile["solids_vy_m_s"][top]), rel=1e-9)
    assert developing["pressure_drop_Pa"] == pytest.approx(profile["p_Pa"][0] - profile["p_Pa"][-1], rel=1e-9)
    if developing["height_90_percent_m"] is not None:
        assert 0 < developing["height_90_percent_m"] <= developing["height_95_percent_m"] < case.height
    solids = run_outputs.read_columns(out / "post" / "solids_map.csv")
    assert solids["x_m"].size == case.nx * case.ny and np.all((0 <= solids["solids_fraction"]) &
                                                             (solids["solids_fraction"] < 0.55))


def test_summary_numbers_are_finite_and_bounded(reported_run):
    out, _, _ = reported_run
    s = json.loads((out / "post" / "summary.json").read_text())
    assert s["run_status"] == "complete"
    assert s["simulated_time_reached"] == pytest.approx(2e-3)
    assert "second half" in s["averaging"]["rule"]
    g = s["G_s"]
    assert math.isfinite(g["mean"]) and g["mean"] >= 0
    assert g["correlation_G_s_star"] == pytest.approx(56.899, rel=1e-4)  # 3 m/s, physics.md 4
    eps_bar = s["porosity_at_H"]["eps_bar"]
    assert 0 < eps_bar < 1
    for probe in s["porosity_at_H"]["probes"].values():
        assert 0 < probe["mean"] <= 1
    back = s["backmixing"]
    assert back["particles_sampled"] > 0 and 0 <= back["fraction_down"] <= 1
    assert back["downward_flux"] >= 0 and math.isfinite(back["net_flux"])
    assert s["clusters"]["times"] == 4 and s["clusters"]["mean_clusters"] >= 0
    inv = s["inventory"]  # refill: the count stays
    assert inv["initial"] == 200 and inv["final_in_riser"] == 200 and inv["min_in_riser"] == 200
    assert 0 < inv["virtual_mean"] <= inv["virtual_max"] <= 200
    for row in np.loadtxt(out / "post" / "radial_profile.csv", delimiter=",", skiprows=1):
        assert 0 < row[1] <= 1


def test_the_statistics_definitions_are_keys_post_may_change(reported_run, tmp_path):
    out, _, _ = reported_run
    own = json.loads((out / "post" / "summary.json").read_text())
    # smoke's riser (4 mm) is lower than the backmixing height (1 cm): said so
    assert own["backmixing"]["below_y"] == 0.004 and own["backmixing"]["whole_riser"] is True
    assert "the whole riser: it is lower than backmixing_height" in (out / "report.html").read_text()
    looser = subprocess.run([str(LIGGFOAM), "post", str(out), "--out", str(tmp_path / "p"), "--set", "dense_eps=0.99",
                             "--set", "backmixing_height=0.002"], capture_output=True, text=True, timeout=300)
    assert looser.returncode == 0, looser.stderr
    other = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert other["clusters"]["dense_eps"] == 0.99 and other["backmixing"]["below_y"] == 0.002
    assert other["backmixing"]["whole_riser"] is False
    # every cell below 0.99 counts as dense: more dense cells than at 0.85
    cells = {name: run_outputs.read_columns(folder / "clusters.csv")["dense_cells"].sum()
             for name, folder in (("own", out / "post"), ("looser", tmp_path / "p"))}
    assert cells["looser"] > cells["own"]
    refused = subprocess.run([str(LIGGFOAM), "post", str(out), "--set", "hamaker=0"], capture_output=True,
                             text=True, timeout=60)
    assert refused.returncode == 2 and "not a statistics key" in refused.stderr
    # a run made before these keys existed is the same run
    from liggfoam.runs.run_folder import run_state
    stored = json.loads((out / "inputs.json").read_text())
    old = tmp_path / "old"
    old.mkdir()
    (old / "inputs.json").write_text(json.dumps({k: v for k, v in stored.items()
                                                 if k not in ("average_from", "dense_eps", "gas_log_every")}))
    (old / "summary.json").write_text(json.dumps({"status": "complete"}))
    assert run_state(run_outputs.load_inputs(out), old) == "complete"
    # and so is one made with the gas's whole log every step (before the
    # table of gas steps: gas_log_every 1), whose log alone differs
    assert run_outputs.load_inputs(old).gas_log_every == 1
    assert run_state(run_outputs.load_inputs(out), old) == "complete"
    (old / "inputs.json").write_text(json.dumps({**stored, "hamaker": 2 * stored["hamaker"]}))
    assert run_state(run_outputs.load_inputs(out), old) == "different"


def test_two_conversions_at_once_leave_every_vtk_file_whole(text_run, tmp_path):
    """The launcher's VTK conversion and a ``post`` on the running run at once:
    two writers of one VTU file at the same moment (two threads released by
    a barrier, a 400,000-particle file so that their writes overlap, ten
    times) both succeed and leave a whole file and no temporary; then two
    converters of the whole run at once leave every file readable with the
    run's counts. With one fixed temporary name per file, the second writer
    found its temporary renamed away by the first."""
    import shutil
    import threading
    from liggfoam.runs import vtk_output
    out = text_run
    case = run_outputs.load_inputs(out)
    step, path = run_outputs.snapshot_files(out)[-1]
    one = vtk_output.particle_mesh(run_outputs.read_particles(path, case.dem_dt), case.diameter / 2)
    copies = -(-400_000 // len(one.points))
    big = meshio.Mesh(np.tile(one.points, (copies, 1)),
                      [("vertex", np.arange(copies * len(one.points)).reshape(-1, 1))],
                      point_data={k: np.concatenate([v] * copies) for k, v in one.point_data.items()})
    target = tmp_path / "big.vtu"
    for _ in range(10):
        barrier, failures = threading.Barrier(2), []

        def write():
            barrier.wait()
            try:
                vtk_output.write_mesh(big, target)
            except OSError as error:
                failures.append(error)
        both = [threading.Thread(target=write) for _ in range(2)]
        for thread in both:
            thread.start()
        for thread in both:
            thread.join()
        assert not failures, failures
        assert len(meshio.read(target).points) == len(big.points)
    assert [p.name for p in tmp_path.iterdir()] == ["big.vtu"]

    run = tmp_path / "run"
    shutil.copytree(out, run, ignore=shutil.ignore_patterns("post", "report.html", "vtk"))
    code = "import sys; from liggfoam.runs import vtk_output; vtk_output.convert_new(sys.argv[1])"
    python = paths.ROOT / ".venv" / "bin" / "python"
    both = [subprocess.Popen([str(python), "-c", code, str(run)], stderr=subprocess.PIPE, text=True)
            for _ in range(2)]
    errors = [p.communicate(timeout=300)[1] for p in both]
    assert [p.returncode for p in both] == [0, 0], errors
    names = sorted(path.name for path in (run / "vtk").iterdir())
    assert not [n for n in names if n.endswith(".tmp")], names
    snaps = run_outputs.snapshot_files(run)
    assert len([n for n in names if n.startswith("particles_") and n.endswith(".vtu")]) == len(snaps)
    for step, path in snaps:
        assert len(meshio.read(run / "vtk" / f"particles_{step}.vtu").points) == len(
            run_outputs.read_particles(path, case.dem_dt))
    for time, folder in run_outputs.field_times(run):
        assert meshio.read(run / "vtk" / f"gas_{folder.name}.vtu").cells_dict["quad"].shape[0] == case.nx * case.ny


def test_open_run_gives_the_run_as_xarray_pyvista_and_pandas(reported_run, text_run):
    """liggfoam.open_run: the gas Dataset's fields equal the cell fields
    pcddFoam wrote (eps_3D exactly, p times rho_g to 1e-12), the particles
    at t (from the series file) equal the text dump's of the same run made
    with dump_format "text" (positions, velocities, in id order), every
    variable, coordinate, input and post column has its unit."""
    import liggfoam
    out, _, _ = reported_run
    run = liggfoam.open_run(out)
    case = run.case
    assert run.status == "complete" and run.summary["status"] == "complete"
    assert run.inputs.loc["hamaker", "unit"] == "J" and run.inputs.loc["width", "value"] == case.width
    assert (run.inputs["unit"] != "").all()
    gas = run.gas()
    times = run_outputs.field_times(out)
    assert list(gas.time.values) == [t for t, _ in times]
    for k in (0, len(times) - 1):
        cells = run_outputs.read_cells(times[k][1], case.nx, case.ny)
        at = gas.sel(time=times[k][0])
        np.testing.assert_array_equal(at["eps_3D"].values, cells.eps)
        np.testing.assert_array_equal(at["eps_2D"].values, cells.eps2d)
        np.testing.assert_allclose(at["p"].values, case.rho_gas * cells.p, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(at["U"].values, cells.u)
        np.testing.assert_array_equal(at["Fp"].sel(component="y").values, cells.fp[..., 1])
    # cell (row j, column i) at its centre
    np.testing.assert_allclose(gas.x.values, (np.arange(case.nx) + 0.5) * case.width / case.nx, rtol=1e-15)
    np.testing.assert_allclose(gas.y.values, (np.arange(case.ny) + 0.5) * case.height / case.ny, rtol=1e-15)
    assert gas["p"].attrs["units"] == "Pa" and gas["U"].attrs["units"] == "m/s" and gas.time.attrs["units"] == "s"
    assert all(gas[v].attrs["units"] and gas[v].attrs["long_name"] for v in gas.data_vars)
    snaps = run_outputs.complete_snapshots(out)
    assert len(snaps) == case.dem_steps // case.dump_every + 1
    np.testing.assert_allclose(run.particles_times(), [s * case.dem_dt for s, _ in snaps], rtol=1e-15)
    step, path = snaps[len(snaps) // 2]
    parts = run_outputs.read_particles(text_run / "dem" / "dump" / f"particles_{step}.txt", case.dem_dt)
    poly = run.particles(step * case.dem_dt)
    np.testing.assert_array_equal(poly.points[:, 0], parts["x"])
    np.testing.assert_array_equal(poly.points[:, 1], parts["y"])
    np.testing.assert_array_equal(poly.point_data["velocity"][:, 1], parts["vy"])
    np.testing.assert_array_equal(poly.point_data["id"], parts["id"])
    assert poly.field_data["step"][0] == step
    every = run.particles()
    assert every.n_blocks == len(snaps) and every[-1].n_points == len(run_outputs.read_particles(snaps[-1][1], case.dem_dt))
    with pytest.raises(LookupError, match="no particle snapshot at t"):
        run.particles(case.end_time * 2)
    tables = run.post()
    assert tables["gs"].attrs["units"]["G_s_kg_m2s"] == "kg/(m2 s)"
    assert tables["axial_profile"].attrs["units"]["p_Pa"] == "Pa"
    np.testing.assert_array_equal(tables["gs"]["G_s_kg_m2s"].to_numpy(),
                                  run_outputs.read_columns(out / "post" / "gs.csv")["G_s_kg_m2s"])


def test_the_pace_of_a_run_is_liggghts_own(reported_run):
    """`liggfoam info` and `batch --status` give a running run's DEM steps
    per second from its LIGGGHTS log alone: over the log's newest LIGGGHTS
    run, its steps over its CPU column's seconds, which is LIGGGHTS's own
    'Loop time of T on N procs for M steps' (M / T) within 2 %; the wall
    time left of a finished run is 0."""
    import re
    from liggfoam.runs.code_logs import clock, pace
    out, _, _ = reported_run
    case = run_outputs.load_inputs(out)
    text = (out / "dem" / "log.liggghts").read_text()
    seconds, steps = re.findall(r"Loop time of (\S+) on \d+ procs for (\d+) steps", text)[-1]
    going = pace(case, text)
    assert going["dem_steps_per_s"] == pytest.approx(int(steps) / float(seconds), rel=0.02)
    assert going["eta_s"] == 0 and going["time"] == pytest.approx(case.end_time, rel=1e-12)
    assert clock(3725.4) == "1:02:05" and clock(float("inf")) == "n/a"


# --- the series file (dump_format "hdf5", the default) --------------------------------

def test_the_series_file_holds_the_dumps_and_the_gas(reported_run, text_run):
    """series.h5 read back with h5py: every snapshot's columns equal the text
    dump of the same run made with dump_format "text" (the dump's printed
    digits, exactly), every gas write equals pcddFoam's time folder (p in
    Pa: rho_g p to 1e-12), t = 0 the initial packing's; units on every array."""
    import h5py
    from liggfoam.runs import series_file, vtk_output
    out, _, _ = reported_run
    case = run_outputs.load_inputs(out)
    texts = run_outputs.snapshot_files(text_run)
    with h5py.File(out / "series.h5", "r") as f:
        parts, gas = f["particles"], f["gas"]
        assert list(parts["step"][:]) == [s for s, _ in texts]
        for k, (step, path) in enumerate(texts):
            want = run_outputs.read_particles(path, case.dem_dt)
            rows = slice(parts["start"][k], parts["start"][k] + parts["count"][k])
            assert parts["time"][k] == step * case.dem_dt
            for name, values in want.columns.items():
                np.testing.assert_array_equal(parts[name][rows], values, err_msg=f"{name} at step {step}")
            np.testing.assert_array_equal(parts["z"][rows], case.diameter / 2)
        for name in list(parts) + list(gas):
            assert "units" in parts.get(name, gas.get(name)).attrs, name
        assert parts["vy"].attrs["units"] == "m/s" and gas["p"].attrs["units"] == "Pa"
        times = run_outputs.field_times(out)
        np.testing.assert_array_equal(gas["time"][1:], [t for t, _ in times])
        for k, (_, folder) in enumerate(times, start=1):
            cells = run_outputs.read_cells(folder, case.nx, case.ny)
            np.testing.assert_array_equal(gas["eps"][k], cells.eps)
            np.testing.assert_array_equal(gas["U"][k], cells.u)
            np.testing.assert_array_equal(gas["Fp"][k], cells.fp)
            np.testing.assert_allclose(gas["p"][k], case.rho_gas * cells.p, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(gas["eps2D"][0], vtk_output.initial_gas(out, case).eps2d)
    # and the toolkit's readers take the file's snapshot for the text one
    step, stored = series_file.stored_snapshots(out)[3]
    assert run_outputs.read_particles(stored, case.dem_dt).columns.keys() == \
        run_outputs.read_particles(texts[3][1], case.dem_dt).columns.keys()


def test_a_run_without_text_dumps_post_processes_alike(reported_run, text_run, tmp_path):
    """post on the series file's snapshots gives the text run's summary, number for number."""
    out, _, _ = reported_run
    done = subprocess.run([str(LIGGFOAM), "post", str(text_run), "--out", str(tmp_path / "post")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    a = json.loads((out / "post" / "summary.json").read_text())
    b = json.loads((tmp_path / "post" / "summary.json").read_text())
    a.pop("run"), b.pop("run")
    assert a == b


def _xdmf_arrays(xdmf_path, grid_name: str, k: int) -> dict:
    """Time k of a temporal collection of series.xdmf, resolved by the XDMF
    rules (an HDF item 'file:/path'; a hyperslab's start, stride, count)
    with h5py: {name: array}, the geometry as 'points' (or 'x', 'y', 'z')."""
    import xml.etree.ElementTree as ET
    import h5py

    def value(item, f):
        if item.get("ItemType") == "HyperSlab":
            block, data = item.findall("DataItem")
            start, stride, count = np.array(block.text.split(), int).reshape(3, -1)
            index = tuple(slice(a, a + s * n, s) for a, s, n in zip(start, stride, count))
            return value(data, f)[index].reshape([int(d) for d in item.get("Dimensions").split()])
        name, path = item.text.strip().split(":")
        assert name == "series.h5"
        return f[path][...]

    root = ET.parse(xdmf_path).getroot()
    collection = next(g for g in root.iter("Grid") if g.get("Name") == grid_name and g.get("GridType") == "Collection")
    grid = collection.findall("Grid")[k]
    with h5py.File(Path(xdmf_path).parent / "series.h5", "r") as f:
        geometry = grid.find("Geometry")
        items = geometry.findall("DataItem")
        out = ({"points": value(items[0], f)} if geometry.get("GeometryType") == "XYZ"
               else dict(zip("xyz", (value(i, f) for i in items))))
        out["time"] = float(grid.find("Time").get("Value"))
        for attr in grid.findall("Attribute"):
            out[attr.get("Name")] = value(attr.find("DataItem"), f)
    return out


def test_the_xdmf_index_points_at_each_time_s_records(reported_run, text_run):
    """series.xdmf, resolved as an XDMF reader does: the particles at each
    time are that step's text dump (the same run with dump_format "text"),
    the gas at each write pcddFoam's fields, on the grid's corners at the
    slab's mid-plane."""
    out, _, _ = reported_run
    case = run_outputs.load_inputs(out)
    for k, (step, path) in enumerate(run_outputs.snapshot_files(text_run)):
        got = _xdmf_arrays(out / "series.xdmf", "particles", k)
        want = run_outputs.read_particles(path, case.dem_dt)
        assert got["time"] == pytest.approx(step * case.dem_dt, rel=1e-12)
        for name in ("x", "y", "vy", "radius", "eps", "id"):
            np.testing.assert_array_equal(got[name], want[name], err_msg=f"{name} at step {step}")
        np.testing.assert_array_equal(got["z"], case.diameter / 2)
    times = run_outputs.field_times(out)
    for k, (time, folder) in enumerate(times, start=1):
        got = _xdmf_arrays(out / "series.xdmf", "gas", k)
        cells = run_outputs.read_cells(folder, case.nx, case.ny)
        assert got["time"] == pytest.approx(time, rel=1e-12)
        np.testing.assert_array_equal(got["eps"], cells.eps)
        np.testing.assert_array_equal(got["U"], cells.u)
    corners = got["points"].reshape(case.ny + 1, case.nx + 1, 3)
    np.testing.assert_allclose(corners[-1, -1], [case.width, case.height, case.diameter / 2], rtol=1e-15)


@pytest.mark.parametrize("which", ["hdf5", "text"])
def test_the_paraview_view_shows_the_run(reported_run, text_run, tmp_path, which):
    """liggfoam view: ParaView's own readers (pvbatch, off-screen) on the
    state it writes hold, at t = 1 ms, the particles of that snapshot (ids and
    v_y as the run stored them) and the gas of that write (eps, cell by
    cell), on one time axis with every particle and gas time; its picture is
    not blank. For the series file and for the text outputs (VTK files and
    pcddFoam's case, whose fields ParaView's OpenFOAM reader holds in 32-bit
    floats)."""
    from liggfoam.analysis import paraview_view
    if shutil.which("pvbatch") is None:
        pytest.skip("ParaView is not installed (make deps installs Debian's paraview)")
    out = reported_run[0] if which == "hdf5" else text_run
    case = run_outputs.load_inputs(out)
    shot = tmp_path / "view.png"
    done = subprocess.run([str(LIGGFOAM), "view", str(out), "--screenshot", str(shot), "--time", "1e-3"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    picture = matplotlib.image.imread(shot)[..., :3]
    assert len(np.unique(picture.reshape(-1, 3), axis=0)) > 200  # spheres and cells, not one colour
    seen = paraview_view.run_paraview("pvbatch", out / "view.py", "--describe", str(tmp_path / "view.json"),
                                      "--time", "1e-3")
    assert seen.returncode == 0, seen.stderr[-2000:]
    view = json.loads((tmp_path / "view.json").read_text())
    step = round(1e-3 / case.dem_dt)
    snapshot = run_outputs.read_particles(dict(run_outputs.complete_snapshots(out))[step], case.dem_dt)
    particles = view["particles"]
    vy = particles["vy"] if which == "hdf5" else [v[1] for v in particles["velocity"]]
    np.testing.assert_array_equal(particles["id"], snapshot["id"])
    np.testing.assert_array_equal(vy, snapshot["vy"])
    assert particles["points"] == len(snapshot)
    folder = next(f for t, f in run_outputs.field_times(out) if abs(t - 1e-3) < 1e-12)
    cells = run_outputs.read_cells(folder, case.nx, case.ny)
    assert view["gas"]["cells"] == case.nx * case.ny
    # (ParaView's OpenFOAM reader holds the fields in 32-bit floats)
    np.testing.assert_allclose(view["gas"]["eps"], cells.eps.ravel(), rtol=1e-12 if which == "hdf5" else 1e-7, atol=0)
    times = {round(t, 12) for t in view["times"]}
    assert {round(s * case.dem_dt, 12) for s, _ in run_outputs.complete_snapshots(out)} <= times
    assert {round(t, 12) for t, _ in run_outputs.field_times(out)} <= times
