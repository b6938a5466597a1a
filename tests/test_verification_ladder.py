"""The verification ladder (cases/verification/, liggfoam verify): coupled
runs of LIGGGHTS and pcddFoam whose answer is known.

- settling: one particle in still gas, one-way momentum coupling; its
  velocity against the drag law integrated by an ODE solver to 1e-11,
  within 1 % of the terminal velocity at every logged time;
- packed-bed: a settled bed, gas at half of Ergun's u_mf, Gidaspow's drag
  (Ergun in a bed this dense); the pressure gradient inside the bed within
  10 % of Ergun's at the bed's porosity, and for two solids the interior
  against the law times the pseudo-2D mapping's factor, the loss at the
  bed's surface a fixed part of a row;
- fluidization: the study's drag, the inlet ramped through u_mf; the
  plateau's pressure drop within 3 % of the bed's buoyant weight per area,
  u_mf read from the curve within 20 % of the drag law's own;
- riser-momentum: a short riser of the study in developed flow; its
  pressure drop within 5 % of the sum of what it carries.
"""

from __future__ import annotations

import json
import math
import subprocess

import pytest

from liggfoam.base import paths

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"


def _run_and_verify(tmp_path_factory, case: str, kind: str, *settings: str) -> dict:
    out = tmp_path_factory.mktemp("verification") / case
    sets = [word for setting in settings for word in ("--set", setting)]
    run = subprocess.run([str(LIGGFOAM), "run", str(paths.CASES / "verification" / case), "--out", str(out), *sets],
                         capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    check = subprocess.run([str(LIGGFOAM), "verify", kind, str(out)], capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
    assert (out / "post" / "verification.png").stat().st_size > 10_000
    return {**json.loads((out / "post" / "verification.json").read_text()), "run_dir": str(out)}


def _verify_again(result: dict, kind: str) -> dict:
    """Another rung's check on the run of a fixture (into RUN_DIR/post_KIND)."""
    out = f"{result['run_dir']}/post_{kind}"
    check = subprocess.run([str(LIGGFOAM), "verify", kind, result["run_dir"], "--out", out], capture_output=True,
                           text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr
    return json.loads(open(f"{out}/verification.json").read())


@pytest.fixture(scope="module")
def settling(tmp_path_factory):
    return _run_and_verify(tmp_path_factory, "settling", "settling")


@pytest.fixture(scope="module")
def packed_bed(tmp_path_factory):
    return _run_and_verify(tmp_path_factory, "packed_bed", "packed-bed")


@pytest.fixture(scope="module")
def fluidization(tmp_path_factory):
    return _run_and_verify(tmp_path_factory, "fluidization", "fluidization")


def test_settling_particle_follows_the_integrated_drag_law(settling):
    assert settling["momentum_coupling"] == "one-way"
    assert settling["drag"] == "law study porosity pcdd correction none"
    assert settling["max_deviation_over_terminal"] < 0.01, settling
    # 4.5 relaxation times: the law is within 1.5 % of its terminal velocity,
    # which the study's law puts 7 % below Stokes (its Re^-0.313 term) and
    # within 1 % of Schiller-Naumann at Re = 0.33: the run has that term.
    assert settling["final_velocity"] == pytest.approx(settling["law_final_velocity"], rel=0.01)
    assert settling["final_velocity"] / settling["stokes_terminal"] < 0.95
    assert settling["final_velocity"] == pytest.approx(settling["schiller_naumann_terminal"], rel=0.02)


# Terminal velocities [mm/s] of the laws at eps_i = 0.85 (from the reference
# kernels): they differ by 2 % (Di Felice, Gidaspow) to a factor 2, except
# Wen & Yu's drag alone and Gidaspow's, one law above eps = 0.8.
TERMINAL_AT_085 = {"study": 61.8, "wen-yu": 53.9, "wen-yu-total": 45.7, "gidaspow": 53.9, "di-felice": 52.7,
                   "beetstra": 31.7}


@pytest.mark.parametrize("law", list(TERMINAL_AT_085))
def test_settling_with_each_law_follows_it(tmp_path_factory, law):
    """The settling rung with every law of the family, the lone particle
    given the PCDD porosity of a suspension (lambda 5.82: eps_i = 0.85,
    where the laws part; a lone particle's own is 0.99994, where they all
    are Schiller-Naumann's): within 1 % of the law integrated at every
    logged time, so a law mixed up with another fails. One exchange every
    40 DEM steps (the gas at rest does not change; eps_i of a lone particle
    neither): a fifth of the rung's cost."""
    result = _run_and_verify(tmp_path_factory, "settling", "settling", f"drag_law={law}", "pcdd_lambda=5.82",
                             "cfd_dt=1e-5")
    assert result["drag"] == f"law {law} porosity pcdd correction none"
    assert result["porosity_seen"] == pytest.approx(0.85, abs=1e-4)
    assert result["max_deviation_over_terminal"] < 0.01, result
    assert result["final_velocity"] == pytest.approx(result["law_final_velocity"], rel=0.01)
    assert -result["law_final_velocity"] * 1e3 == pytest.approx(TERMINAL_AT_085[law], rel=0.02)


@pytest.fixture(scope="module")
def two_way_settling(tmp_path_factory):
    return {reading: _run_and_verify(tmp_path_factory, "settling", "settling", "momentum_coupling=two-way",
                                     f"pseudo_2d={reading}")
            for reading in ("study", "consistent")}


def test_consistent_pseudo_2d_brings_two_way_settling_towards_the_law(two_way_settling):
    """A lone particle with two-way coupling drags the gas of its cell (a
    twentieth of its mass) down with it. With the study's reading the gas
    takes its whole drag: measured 1.76 times the one-way law's velocity at
    40 ms. With the consistent reading it takes the 3D bed's share, (1 -
    eps_3D) / ((2/3)(1 - eps_2D)) = 0.25 for one particle in a 250 um cell:
    measured 1.22 times. Asserted: the ordering, and each within its
    measured figure by 0.1 (a reading swapped or the weight lost fails)."""
    ratio = {r: v["final_velocity"] / v["law_final_velocity"] for r, v in two_way_settling.items()}
    assert ratio["consistent"] < ratio["study"]
    assert abs(ratio["consistent"] - 1) < abs(ratio["study"] - 1)
    assert ratio["study"] == pytest.approx(1.76, abs=0.1), ratio
    assert ratio["consistent"] == pytest.approx(1.22, abs=0.1), ratio


@pytest.fixture(scope="module")
def packed_bed_glass(tmp_path_factory):
    return _run_and_verify(tmp_path_factory, "packed_bed_glass", "packed-bed")


def test_packed_bed_pressure_gradient_is_ergun(packed_bed):
    assert packed_bed["drag"] == "law gidaspow porosity cell correction none"
    assert packed_bed["interior_rows"] >= 1, "the bed must be two cell rows deep below its surface"
    assert packed_bed["ratio_to_ergun"] == pytest.approx(1.0, abs=0.10), packed_bed
    # below minimum fluidization: the gas carries less than the bed's weight
    assert packed_bed["pressure_drop"] < 0.8 * packed_bed["buoyant_weight_per_area"]


@pytest.mark.parametrize("bed", ["packed_bed", "packed_bed_glass"])
def test_where_a_packed_bed_departs_from_its_law(bed, request):
    """Two solids (54 um FCC, Geldart A, cells 4.6 d_p, 3.5 rows of bed;
    150 um glass, Geldart B, cells 6 d_p, 6 rows), Gidaspow's law: its
    fixed-bed gradient is Ergun's (the law integrated by verification's own
    kernel, to 1e-9); inside the bed the gas carries the law times the
    pseudo-2D mapping's factor (2/3)(1 - eps_2D) / (1 - eps_3D) of its
    cells, measured 0.4 % apart on both (tolerance 1.5 %: a drag reaction
    lost or doubled, or the slip taken superficial, is tens of per cent);
    the whole bed misses about a third of a row at its surface whatever its
    depth, measured 0.29 and 0.34 rows (bounds 0.1-0.5 rows: a surface
    cell that carries no drag, or none lost, fails); and the gas's cell
    velocity follows its face fluxes between the bed's cells (rms 3-7 % of
    u0, bound 12 %: the glass bed at a tenth of its CFD time step, where
    the two decouple, measures 29 %)."""
    result = request.getfixturevalue(bed)
    assert result["law_gradient"] == pytest.approx(result["ergun_gradient"], rel=1e-9)
    assert result["ratio_to_law"] == pytest.approx(result["interior_count_factor"], rel=0.015), result
    assert 0.1 < result["surface_loss_rows"] < 0.5, result
    assert result["interior_cells_at_eps_min"] == 1.0
    assert result["face_flux_mismatch"]["dense_faces"] > 100
    assert result["face_flux_mismatch"]["dense_rms"] < 0.12, result["face_flux_mismatch"]


def test_fluidized_bed_carries_its_buoyant_weight(fluidization):
    assert fluidization["plateau_over_weight"] == pytest.approx(1.0, abs=0.03), fluidization
    # a fixed-bed branch below the plateau, and the plateau reached
    assert fluidization["fixed_bed_points"] >= 5
    # u_mf from the curve (fixed-bed line meets plateau) against the law's own
    # at the bed's measured porosities (the particles' eps_i, the cells'):
    # measured 14 % above it, of which about 8 % is the drag the whole-bed
    # pressure drop misses at the bed's surface (the packed-bed rung: 0.90 of
    # Ergun cell by cell against 0.99 inside the bed), which lowers the
    # fixed-bed slope; a drag law off by its porosity factor (eps_i^-1.7 =
    # 2.8 here) or by the pressure force's share (a factor 2) fails.
    assert fluidization["minimum_fluidization"] == pytest.approx(fluidization["law_minimum_fluidization"], rel=0.2)


@pytest.fixture(scope="module")
def plug(tmp_path_factory):
    # the plug rung's plug cut to 20 rows (1.1 mm, 920 particles) in a
    # shorter riser, 10 ms at rest, the ramp to 20 mm/s over 40 ms (it moves
    # at about 9 mm/s)
    return _run_and_verify(tmp_path_factory, "plug", "plug", "n_particles=920",
                           f"packing_height={20 * 2.5e-3 / 46!r}", "height=4e-3", "ny=16", "inlet_velocity=0.02",
                           "inlet_ramp_start=0.01", "inlet_ramp_time=0.04", "end_time=0.04")


def test_a_cohesionless_plug_first_moves_at_its_weight(plug):
    """A plug packed at rest, no attraction, lifted by the ramped gas: it
    first moves (its mean velocity above 1 % of the Stokes terminal
    velocity) once the gas's pressure drop across it reaches its buoyant
    weight per area: a body force with both ends free, which the walls
    cannot hold (0.97), and below Janssen's bound of what they could add at
    most (the walls' share of the plug's weight at rest)."""
    # Rankine's K in its other form, tan^2(45 deg - phi/2), tan phi = 0.3
    rankine = math.tan(math.pi / 4 - math.atan(plug["friction"]) / 2) ** 2
    assert plug["janssen_a"] == pytest.approx(2 * plug["friction"] * rankine * plug["aspect_ratio"], rel=1e-12)
    assert plug["plug_height"] == pytest.approx(20 * 2.5e-3 / 46, rel=0.02)
    assert 0.97 <= plug["onset_over_weight"] <= plug["janssen_bound_over_weight"], plug


@pytest.fixture(scope="module")
def riser_momentum(tmp_path_factory):
    return _run_and_verify(tmp_path_factory, "riser_momentum", "riser-momentum")


def test_riser_pressure_drop_is_its_momentum_balance(riser_momentum):
    r = riser_momentum
    assert r["samples"] >= 50
    assert abs(r["imbalance_over_pressure_drop"]) < 0.05, r
    # the terms are not negligible: the particles fed at rest at the bottom
    # are accelerated up the riser, and that is most of the drop here
    assert r["solids_momentum_out"] > 5 * r["solids_weight"] > 0
    assert r["wall_friction_on_solids"] > 0 and r["wall_friction_on_gas"] > 0
    # the gas's own balance (the drag it takes, the pressure on its solid
    # volume) closes too: measured 0.3 %
    assert abs(r["gas_balance"]["imbalance_over_pressure_drop"]) < 0.05, r["gas_balance"]


def test_every_law_has_a_settling_rung():
    from liggfoam.models import drag
    assert set(TERMINAL_AT_085) == set(drag.LAWS)
