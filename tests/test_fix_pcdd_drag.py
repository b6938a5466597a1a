"""fix pcdd/drag against the reference kernels (liggfoam.models.kernels) and the
shared vectors: eps_i and lambda on the vector particle set (1e-10) and the
terminal velocity of a single particle in a uniform upward gas against the
integrated reference equation (0.5 %). The per-atom drag of every drag
choice: tests/test_drag_family.py."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from liggfoam.models import drag
from liggfoam.models import kernels as k
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d
from liggfoam.coupling.vectors import VECTORS_DIR

from liggghts_runs import dump_per_atom, outputs_by_environment, printed, run_liggghts

MAT = Material()


def _porosity_input(state: dict, extra: str, ranks: int) -> str:
    h = state["h"]
    return (header(state["domain_width"], state["domain_height"], MAT,
                   ghost_reach=3 * h if ranks > 1 else None)
            + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
            + "timestep        2.5e-7\n"
            + create_particles(state["x"], state["y"], MAT)
            + f"fix             drag all pcdd/drag gas uniform 0.0 1.0 0.0 0.0 {extra}\n"
            + "dump            d all custom 1 eps.dump id f_drag[1]\n"
            + 'dump_modify     d sort id format "%d %.17g"\n'
            + "thermo_style    custom step atoms f_drag\nthermo_modify   format float %.17g\n"
            + "run             0\n"
            + "variable        lam equal f_drag\n"
            + "variable        virtual equal f_drag[4]\n"
            + 'print           "LAMBDA ${lam}"\n'
            + 'print           "VIRTUAL ${virtual}"\n')


@pytest.mark.parametrize("ranks", [1, 2])
@pytest.mark.parametrize("mirror", ["none", "walls", "walls+bottom"])
def test_porosity_and_lambda_match_reference_vectors(tmp_path, ranks, mirror):
    """eps_i and lambda with each choice of virtual particles against the
    reference kernels' vectors (1e-10), and the number of virtual particles
    (the mirror images within 3h of the walls) exactly."""
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    want = state if mirror == "none" else state["mirror"][mirror]
    text = run_liggghts(tmp_path, _porosity_input(state, f"mirror {mirror}", ranks), ranks=ranks)
    assert printed(text, "LAMBDA")[0] == pytest.approx(want["lambda"], rel=1e-10)
    assert printed(text, "VIRTUAL")[0] == want.get("virtual_particles", 0)
    assert "fix pcdd/drag: lambda = " in text
    plain = float(text.split("fix pcdd/drag: without virtual particles lambda = ")[1].split()[0])
    assert plain == pytest.approx(state["lambda"], rel=1e-10)
    eps = dump_per_atom(tmp_path, "eps.dump")[:, 1]
    np.testing.assert_allclose(eps, want["eps"], rtol=1e-10, atol=0)
    # The set has particles at the walls and a close-packed cluster: eps_i
    # from about 0.52 in the cluster to 0.91.
    assert min(want["eps"]) < 0.6 and np.ptp(want["eps"]) > 0.3


def test_mirror_particles_are_the_default(tmp_path):
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    text = run_liggghts(tmp_path, _porosity_input(state, "", 1))
    assert printed(text, "LAMBDA")[0] == pytest.approx(state["mirror"]["walls"]["lambda"], rel=1e-10)


def test_a_particle_at_a_wall_sees_the_bulk_porosity_with_mirrors(tmp_path):
    """A uniform square lattice filling the riser (spacing 1.5 d_p, a row of
    centres at x = s/2 from each wall): with mirror images of the side walls
    every particle of a row sees the same neighbourhood as one in the middle
    (its mirror images continue the lattice), so eps_i at the walls equals the
    bulk value to 1 %; without them the wall particles miss part of their
    kernel and see a higher porosity (more than 1 % off)."""
    spacing = 1.5 * MAT.diameter
    width, height = 20 * spacing, 60 * spacing
    xs = (np.arange(20) + 0.5) * spacing
    ys = (np.arange(60) + 0.5) * spacing
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    state = {"h": 2.5 * MAT.diameter, "domain_width": width, "domain_height": height,
             "x": X.ravel().tolist(), "y": Y.ravel().tolist()}
    middle_rows = (Y.ravel() > 15 * spacing) & (Y.ravel() < 45 * spacing)  # away from the top and bottom
    at_wall = middle_rows & ((X.ravel() < spacing) | (X.ravel() > width - spacing))
    bulk = middle_rows & (np.abs(X.ravel() - width / 2) < spacing)
    for mirror, close in (("walls", True), ("none", False)):
        folder = tmp_path / mirror.replace("+", "_")
        folder.mkdir()
        run_liggghts(folder, _porosity_input(state, f"mirror {mirror} lambda 1.0", 1))
        eps = dump_per_atom(folder, "eps.dump")[:, 1]
        off = np.abs(eps[at_wall] / eps[bulk].mean() - 1).max()
        assert (off < 0.01) == close, f"mirror {mirror}: wall eps off the bulk by {off:.3%}"
        reference = k.pcdd_porosity(state["x"], state["y"], MAT.diameter, state["h"], 1.0,
                                    width=width, mirror=mirror)
        np.testing.assert_allclose(eps, reference, rtol=1e-10)


def test_given_lambda_is_used(tmp_path):
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    run_liggghts(tmp_path, _porosity_input(state, "lambda 0.8", 1))
    eps = dump_per_atom(tmp_path, "eps.dump")[:, 1]
    want = k.pcdd_porosity(state["x"], state["y"], MAT.diameter, state["h"], 0.8,
                           width=state["domain_width"], mirror="walls")
    np.testing.assert_allclose(eps, want, rtol=1e-10)


def test_unknown_model_is_named(tmp_path):
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    text = run_liggghts(tmp_path, _porosity_input(state, "model ergun", 1), expect_failure=True)
    assert "unknown model 'ergun' (known: pcdd, pcdd-wenyu, wenyu-cell, gidaspow-cell;" in text


def test_the_retired_skin_keyword_says_why(tmp_path):
    """The kernel sums kept a pair list with a skin; they now bin the
    particles at every update, and an input that still gives a skin is
    told so rather than having it ignored."""
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    text = run_liggghts(tmp_path, _porosity_input(state, "skin 4e-5", 1), expect_failure=True)
    assert "'skin' is retired: the kernel sums bin the particles afresh at every update" in text


def test_ghost_cutoff_too_short_is_refused(tmp_path):
    state = json.loads((VECTORS_DIR / "porosity.json").read_text())
    script = _porosity_input(state, "", 1)  # no 'communicate ... cutoff'
    text = run_liggghts(tmp_path, script, ranks=2, expect_failure=True)
    assert "add 'communicate single vel yes cutoff" in text


def test_terminal_velocity_in_uniform_upward_gas(tmp_path):
    """One particle released at rest in gas rising at 0.5 m/s: its velocity
    over 40 ms against the reference ODE m dv/dt = -m g + F_d(u - v), and its
    final value against the terminal velocity F_d(u - v_t) = m g."""
    u_gas, lam, dt, t_end = 0.5, 1.0, 1e-6, 0.04
    eps_i = float(k.pcdd_porosity([0.0], [0.0], MAT.diameter, 2.5 * MAT.diameter, lam)[0])
    m = MAT.mass

    def drag_up(slip):
        return float(drag.DragChoice().force(np.array([0.0, slip]), np.zeros(2), eps_i, MAT.diameter,
                                             1.28, 1.7e-5)[1])

    v_terminal = u_gas - brentq(lambda s: drag_up(s) - m * 9.81, 1e-9, 10.0)
    ode = solve_ivp(lambda t, v: [-9.81 + drag_up(u_gas - v[0]) / m], (0, t_end), [0.0],
                    t_eval=[0.005, 0.01, 0.02, t_end], rtol=1e-10, atol=1e-12)

    script = (header(2e-3, 0.1, MAT)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + f"timestep        {dt!r}\n" + create_particles([1e-3], [1e-3], MAT)
              + f"fix             drag all pcdd/drag lambda {lam} gas uniform 0.0 {u_gas!r} 0.0 0.0\n"
              + "fix             gravity all gravity 9.81 vector 0.0 -1.0 0.0\n"
              + "fix             integrate all nve/sphere\n" + pseudo_2d()
              + "variable        vy equal vy[1]\n"
              + "".join(f"run             {n}\nprint           \"VY {float(t)!r} ${{vy}}\"\n"
                        for t, n in zip(ode.t, np.diff(np.round(np.concatenate([[0], ode.t]) / dt)).astype(int))))
    text = run_liggghts(tmp_path, script)
    import re
    got = {float(t): float(vy) for t, vy in re.findall(r"^VY (\S+) (\S+)$", text, re.MULTILINE)}
    for t, want in zip(ode.t, ode.y[0]):
        assert got[float(t)] == pytest.approx(want, rel=5e-3), f"t = {t}"
    assert got[t_end] == pytest.approx(v_terminal, rel=5e-3)
    assert v_terminal < u_gas  # settles relative to the gas


def test_gas_from_a_cell_file(tmp_path):
    """A cell file with a linear velocity field: at particles inside the hull
    of the cell centres the bilinear value is the field's, exactly (1e-12);
    the cell porosity is that of the cell holding the particle."""
    nx, ny, width, height = 4, 6, 1e-3, 3e-3
    dx, dy = width / nx, height / ny
    xc, yc = (np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dy

    def ux(x, y):
        return 0.1 + 30.0 * x - 5.0 * y

    def uy(x, y):
        return 1.2 - 20.0 * x + 40.0 * y

    eps_cells = 0.5 + 0.4 * np.arange(nx * ny) / (nx * ny)
    rows = [f"{float(ux(xc[i], yc[j]))!r} {float(uy(xc[i], yc[j]))!r} 0.0 -12.5 {float(eps_cells[i + nx * j])!r}"
            for j in range(ny) for i in range(nx)]
    (tmp_path / "gas.txt").write_text(f"# linear test field\ngrid {nx} {ny} 0 {width!r} 0 {height!r}\n"
                                      + "\n".join(rows) + "\n")
    rng = np.random.default_rng(9)
    x = rng.uniform(xc[0], xc[-1], 15)
    y = rng.uniform(yc[0], yc[-1], 15)
    script = (header(width, height, MAT)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + "timestep        2.5e-7\n" + create_particles(x, y, MAT)
              + "fix             drag all pcdd/drag lambda 1.0 gas file gas.txt\n"
              + "dump            d all custom 1 gas.dump id f_drag[5] f_drag[6] f_drag[8] f_drag[10]\n"
              + 'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g"\n'
              + "run             0\n")
    run_liggghts(tmp_path, script)
    got = dump_per_atom(tmp_path, "gas.dump")
    np.testing.assert_allclose(got[:, 1], ux(x, y), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(got[:, 2], uy(x, y), rtol=1e-12, atol=1e-14)
    cells = np.clip((x // dx).astype(int), 0, nx - 1) + nx * np.clip((y // dy).astype(int), 0, ny - 1)
    np.testing.assert_array_equal(got[:, 3], eps_cells[cells])
    np.testing.assert_allclose(got[:, 4], -12.5, rtol=1e-14)  # bilinear weights sum to 1


def _cpu_flags() -> set[str]:
    lines = [l for l in Path("/proc/cpuinfo").read_text().splitlines() if l.startswith("flags")]
    return set(lines[0].split(":", 1)[1].split()) if lines else set()


@pytest.mark.skipif("avx2" not in _cpu_flags(), reason="the processor has no AVX2")
def test_the_kernel_sums_eight_four_or_one_pair_at_a_time_give_the_same_bits(tmp_path):
    """The PCDD sums take eight pairs at a time where the processor has
    AVX-512, four with AVX2, one elsewhere; the same operations in the same
    order and fixed-point sums make them the same bits. Case 1's initial
    riser (8230 particles), eps_i and the drag after 16 steps, written to 17
    digits, every way the processor has (LIGGFOAM_SUMS_PATH)."""
    from liggfoam.bench.dem_steps import dem_input
    from liggfoam.inputs.liggghts_pieces import Material

    script = dem_input(True, True, 16, Material()).replace(
        "run             16", "dump            d all custom 16 eps.txt id f_drag[1] f_drag[2] f_drag[3]\n"
                              'dump_modify     d format "%d %.17g %.17g %.17g"\nrun             16')
    ways = ["avx512", "avx2", "scalar"] if {"avx512f", "avx512dq"} <= _cpu_flags() else ["avx2", "scalar"]
    texts = outputs_by_environment(tmp_path, script, {way: {"LIGGFOAM_SUMS_PATH": way} for way in ways}, "eps.txt")
    assert texts["scalar"].count("\n") > 8230
    for path in ways:
        assert texts[path] == texts["scalar"], f"the {path} path's sums differ from one pair at a time"
