"""pair vdw/hamaker (physics.md 3.4) between two particles at a set surface gap,
against the closed form F = H_a d_p / (24 max(s, H0)^2) for equal diameters,
zero beyond the cut-off gap; attractive, equal and opposite. Checked with
newton on and off and with the two particles on one rank and on two.

Reference: liggfoam.models.kernels.vdw_force, 1e-10 relative (the gap is the
difference of two positions of about 1e-4 m, a round-off of 1e-20 m, which
is 3e-11 of H0)."""

from __future__ import annotations

import re

import numpy as np

import pytest

from liggfoam.models import kernels
from liggfoam.base.mpi import run_mpi

from conftest import INPUTS

D_P, H0, HAMAKER, CUT_GAP = 54e-6, 0.4e-9, 1e-20, 2.7e-5


def expected_force(gap: float) -> float:
    return float(kernels.vdw_force(gap, HAMAKER, D_P, h0=H0, cutoff=CUT_GAP))


def pair_force(tmp_path, exe, ranks, newton, gap):
    tangential = "no_history" if newton == "on" else "history"  # pair gran's rule
    log = tmp_path / f"vdw_{ranks}_{newton}_{gap}.log"
    code = run_mpi(ranks, [str(exe), "-in", str(INPUTS / "vdw_pair.in"), "-log", "none",
                           "-var", "gap", repr(gap), "-var", "newton", newton,
                           "-var", "tangential", tangential, "-var", "hamaker", repr(HAMAKER)],
                   cwd=tmp_path, log=log, timeout=120)
    text = log.read_text(errors="replace")
    assert code == 0, text[-2000:]
    match = re.search(r"^VDW_RESULT (\S+) (\S+) (\S+)$", text, re.MULTILINE)
    assert match, text[-2000:]
    return [float(v) for v in match.groups()]


@pytest.mark.parametrize("ranks", [1, 2])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("gap", [1e-10, H0, 10 * H0, 1e-8, 2e-5, 3e-5],
                         ids=["below-H0", "H0", "10H0", "10nm", "20um-inside-cutoff",
                              "30um-beyond-cutoff"])
def test_force_matches_closed_form(tmp_path, liggghts_pcdd, ranks, newton, gap):
    fx1, fy1, fx2 = pair_force(tmp_path, liggghts_pcdd, ranks, newton, gap)
    want = expected_force(gap)
    # Particle 1 is on the left: attraction pulls it to +x, particle 2 to -x.
    assert fx1 == pytest.approx(want, rel=1e-10, abs=0.0)
    assert fx2 == -fx1
    assert fy1 == 0.0


def test_unknown_keyword_is_rejected_by_name(tmp_path, liggghts_pcdd):
    script = tmp_path / "bad.in"
    script.write_text((INPUTS / "vdw_pair.in").read_text().replace("cutgap 2.7e-5", "cutgapp 2.7e-5"))
    log = tmp_path / "bad.log"
    code = run_mpi(1, [str(liggghts_pcdd), "-in", str(script), "-log", "none",
                       "-var", "gap", "1e-8", "-var", "newton", "off", "-var", "tangential",
                       "history", "-var", "hamaker", "1e-20"], cwd=tmp_path, log=log, timeout=60)
    assert code != 0
    assert "unknown keyword 'cutgapp'" in log.read_text(errors="replace")



def test_h0_is_required_and_caps_the_force_at_its_value(tmp_path, liggghts_pcdd):
    # h0 is the material's (a case key), so the style has no value of its own:
    # without it the input stops naming it; with another value the force at
    # a gap below it is the closed form's cap at that value.
    def run(text, name, gap):
        script = tmp_path / f"{name}.in"
        script.write_text(text)
        log = tmp_path / f"{name}.log"
        code = run_mpi(1, [str(liggghts_pcdd), "-in", str(script), "-log", "none", "-var", "gap", repr(gap),
                           "-var", "newton", "off", "-var", "tangential", "history", "-var", "hamaker",
                           repr(HAMAKER)], cwd=tmp_path, log=log, timeout=60)
        return code, log.read_text(errors="replace")
    source = (INPUTS / "vdw_pair.in").read_text()
    assert "h0 0.4e-9 " in source
    code, text = run(source.replace("h0 0.4e-9 ", ""), "no_h0", 1e-8)
    assert code != 0 and "give h0, the minimum separation" in text
    code, text = run(source.replace("h0 0.4e-9 ", "h0 1.6e-9 "), "h0_x4", 1e-9)
    assert code == 0, text[-2000:]
    fx1 = float(re.search(r"^VDW_RESULT (\S+) ", text, re.MULTILINE).group(1))
    want = float(kernels.vdw_force(1e-9, HAMAKER, D_P, h0=1.6e-9, cutoff=CUT_GAP))
    assert want == pytest.approx(expected_force(1.6e-9), rel=1e-15)
    assert fx1 == pytest.approx(want, rel=1e-10, abs=0.0)

# --- A moving bed: every pair within the cut-off, after the list is reused ---

BED_SIZE = 1.2e-3  # a square of the slab's plane [m], away from the box faces
MARGIN = 3e-4


def bed_places(count: int, seed: int) -> "np.ndarray":
    """Random non-overlapping discs (random sequential addition)."""
    rng = np.random.default_rng(seed)
    placed = np.empty((0, 2))
    while len(placed) < count:
        p = MARGIN + rng.random(2) * BED_SIZE
        if len(placed) == 0 or np.min(np.hypot(*(placed - p).T)) >= D_P:
            placed = np.vstack([placed, p])
    return placed


def bed_input(places) -> str:
    lines = [f"create_atoms    1 single {x!r} {y!r} {0.5 * D_P!r} units box" for x, y in places.tolist()]
    side = BED_SIZE + 2 * MARGIN
    return f"""\
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          domain block 0 {side!r} 0 {side!r} 0 {D_P!r} units box
create_box      1 domain
neighbor        2.7e-5 bin
neigh_modify    delay 0
pair_style      vdw/hamaker {HAMAKER!r} h0 {H0!r} cutgap {CUT_GAP!r}
pair_coeff      * *
{chr(10).join(lines)}
set             atom * diameter {D_P!r} density 930
# Velocities of up to 0.5 m/s varying from particle to particle (a
# function of the place, so the same on any number of ranks).
variable        vx atom 0.5*sin(7.919e6*x+1.04729e7*y)
variable        vy atom 0.5*cos(1.3007e7*x-6.1e6*y)
velocity        all set v_vx v_vy 0.0 units box
fix             integrate all nve/sphere
fix             planar all setforce NULL NULL 0.0
timestep        2.5e-7
thermo          100
dump            forces all custom 400 forces.txt id x y z fx fy fz
dump_modify     forces format "%d %.17g %.17g %.17g %.17g %.17g %.17g" sort id
run             400
"""


def brute_force(x, y):
    """Each particle's vdW force summed over all others (closed form)."""
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    r = np.hypot(dx, dy)
    np.fill_diagonal(r, np.inf)
    magnitude = kernels.vdw_force(r - D_P, HAMAKER, D_P, h0=H0, cutoff=CUT_GAP)
    # attraction: towards the other particle, -(x_i - x_j) / r
    return -(magnitude * dx / r).sum(axis=1), -(magnitude * dy / r).sum(axis=1)


@pytest.mark.parametrize("ranks", [1, 2])
def test_moving_bed_gets_every_pair_within_the_cut_off(tmp_path, liggghts_pcdd, ranks):
    """250 particles (area fraction 0.40) moving at up to ~0.5 m/s for 400
    steps, about two skins: the style's pair list is renewed whenever LIGGGHTS
    re-neighbours and reused in between. At the last step each particle's
    force must be the sum over all pairs within the cut-off gap (an O(N^2)
    sum of the closed form). Fails if a pair that came within reach since a
    build is missing (a list without the skin) or a pair is counted twice
    (an owned-ghost pair added on both ranks)."""
    places = bed_places(250, seed=3)
    (tmp_path / "bed.in").write_text(bed_input(places))
    log = tmp_path / "bed.log"
    code = run_mpi(ranks, [str(liggghts_pcdd), "-in", "bed.in", "-log", "none"], cwd=tmp_path, log=log,
                   timeout=120)
    text = log.read_text(errors="replace")
    assert code == 0, text[-2000:]
    builds = int(re.search(r"Neighbor list builds = (\d+)", text).group(1))
    assert builds >= 4, f"the particles should re-neighbour several times; {builds} builds"
    rows = (tmp_path / "forces.txt").read_text().splitlines()
    start = max(n for n, r in enumerate(rows) if r.startswith("ITEM: ATOMS")) + 1  # the last step's
    data = np.array([[float(v) for v in r.split()] for r in rows[start:]])
    assert len(data) == 250
    moved = np.hypot(data[:, 1] - places[:, 0], data[:, 2] - places[:, 1]).max()
    assert moved > 2.7e-5, f"the particles moved at most {moved:.3g} m, less than a skin"
    fx, fy = brute_force(data[:, 1], data[:, 2])
    scale = kernels.vdw_force(H0, HAMAKER, D_P, h0=H0)  # the largest pair force
    pairs = np.count_nonzero(np.abs(fx) + np.abs(fy))
    assert pairs > 100, f"only {pairs} particles feel a force: the bed is too dilute to test"
    np.testing.assert_allclose(data[:, 4], fx, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(data[:, 5], fy, rtol=0, atol=1e-10 * scale)
    assert np.all(data[:, 6] == 0.0)


def test_eight_pairs_at_a_time_give_the_bits_of_one_at_a_time(tmp_path, liggghts_pcdd):
    """The style's pair forces go eight at a time where the processor has
    AVX-512 (adding only the pairs within the cut-off: the others' forces
    are zero), one at a time elsewhere (adding every listed pair): the
    same bits. Case 1's riser with van der Waals and PCDD drag, every
    particle's place, velocity and force after 200 steps (several of
    LIGGGHTS's re-neighbourings), written to 17 digits, both ways; the
    test is void on a processor without AVX-512 (both ways are then one)."""
    from liggghts_runs import outputs_by_environment
    from liggfoam.bench.dem_steps import dem_input
    from liggfoam.inputs.liggghts_pieces import Material

    script = dem_input(True, True, 200, Material()).replace(
        "run             200", "dump            d all custom 200 out.txt id x y vx vy fx fy\n"
                               'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g"\n'
                               "run             200")
    texts = outputs_by_environment(tmp_path, script, {"vector": {}, "scalar": {"LIGGFOAM_VDW_PATH": "scalar"}},
                                   "out.txt")
    assert texts["scalar"].count("\n") > 2 * 8230
    assert texts["vector"] == texts["scalar"]
