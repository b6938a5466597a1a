"""The drag family (physics.md 3.2a): the plugin's laws and corrections
(liggghts_plugin/src/drag_*.cpp, through build/tests/drag_law_check) against
the reference kernels (liggfoam.models.drag), written apart:

- the two lists of laws, porosities, corrections with their parameters and
  older names agree (and the comparison sees a planted difference);
- every law x correction at a grid of porosities (eps_mf to 1) and particle
  Reynolds numbers (1e-3 to 100) to 1e-12 relative;
- EMMS's omega against the published coefficients evaluated by hand at
  eps = 0.74, 0.80, 0.82 on both sides, 0.85, 0.90, 0.97 on both sides, 1.0
  (1e-12), and the ratios to Wen & Yu's eps^-2.65 that physics.md quotes;
- the filtered correction at this riser's grid between 0.7 and 0.95;
- the older names (pcdd, pcdd-wenyu, wenyu-cell, gidaspow-cell) give the
  bytes they gave before the family, in a 1000-step DEM run.
"""

from __future__ import annotations

import hashlib
import subprocess

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.models import drag
from liggfoam.models import kernels as k
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d

from liggghts_runs import dump_per_atom, run_liggghts

HARNESS = paths.ROOT / "build" / "tests" / "drag_law_check"
MAT = Material()
D_P, RHO, MU = MAT.diameter, 1.28, 1.7e-5
# Parameters of the corrections that take some: the filtered one at the
# riser's cells, (dx dy d_p)^(1/3), and the study's particle.
V_T = drag.stokes_terminal_velocity(D_P, MAT.density, RHO, MU, 9.81)
PARAMETERS = {"constant": {"factor": 0.37},
              "filtered": {"filter_size": (0.25e-3 * 0.25e-3 * D_P) ** (1 / 3), "terminal_velocity": V_T,
                           "gravity": 9.81}}


def _harness(rows: str, *flags: str) -> np.ndarray:
    assert HARNESS.is_file(), "run 'make build'"
    out = subprocess.run([str(HARNESS), *flags], input=rows, capture_output=True, text=True, check=True).stdout
    return np.array([line.split() for line in out.splitlines()], dtype=float)


def _token(law: str, correction: str) -> str:
    params = PARAMETERS.get(correction, {})
    return f"{law}/{correction}" + (":" + ",".join(f"{n}={v!r}" for n, v in params.items()) if params else "")


def _choice(law: str, correction: str, porosity: str = "pcdd") -> drag.DragChoice:
    return drag.DragChoice(law, porosity, correction, tuple(PARAMETERS.get(correction, {}).items()))


# --- the two lists ------------------------------------------------------------------

def python_family() -> list[str]:
    """The reference table in the harness's --list form."""
    return ([f"law {name}" for name in drag.LAWS] + [f"porosity {name}" for name in drag.POROSITIES]
            + [" ".join(["correction", name, *(p.name for p in c.parameters)]) for name, c in drag.CORRECTIONS.items()]
            + [f"alias {name} {law} {porosity}" for name, (law, porosity) in drag.ALIASES.items()])


def family_differences(cpp_lines: list[str], python_lines: list[str]) -> list[str]:
    """Records in one list and not the other (a law's 'needs' is the C++ side's note)."""
    def key(line: str) -> str:
        words = line.split()
        return " ".join(words[:2]) if words[0] == "law" else line
    cpp, py = [key(line) for line in cpp_lines], [key(line) for line in python_lines]
    return ([f"only in C++: {line}" for line in cpp if line not in py]
            + [f"only in Python: {line}" for line in py if line not in cpp]
            + ([] if [l for l in cpp if l in py] == [l for l in py if l in cpp] else ["the order differs"]))


def test_cpp_and_python_list_the_same_family():
    assert HARNESS.is_file(), "run 'make build'"
    cpp = subprocess.run([str(HARNESS), "--list"], capture_output=True, text=True, check=True).stdout.splitlines()
    assert family_differences(cpp, python_family()) == []
    # A planted difference is seen: a parameter renamed, a law dropped.
    planted = [line.replace("filter_size", "filter_width") for line in python_family()]
    assert any("filter_width" in d for d in family_differences(cpp, planted))
    assert family_differences(cpp, [l for l in python_family() if l != "law beetstra"]) == [
        "only in C++: law beetstra"]


def test_every_correction_parameter_comes_from_case_keys():
    """A case gives every parameter of every correction (RunCase.drag_choice),
    from the keys the table names."""
    from dataclasses import fields
    from liggfoam.inputs.case import RunCase
    keys = {f.name for f in fields(RunCase)}
    for name, correction in drag.CORRECTIONS.items():
        choice = RunCase(drag_correction=name).drag_choice
        assert choice.problems() == [], name
        assert all(np.isfinite(v) and v > 0 for _, v in choice.parameters), choice
        for p in correction.parameters:
            assert set(p.case_key.split(", ")) <= keys, (name, p)
    filtered = dict(RunCase(drag_correction="filtered").drag_choice.parameters)
    assert filtered["filter_size"] == pytest.approx(PARAMETERS["filtered"]["filter_size"], rel=1e-12)
    assert filtered["terminal_velocity"] == pytest.approx(V_T, rel=1e-12)


# --- values -------------------------------------------------------------------------

EPS_GRID = np.unique(np.concatenate([np.linspace(k.EPS_MIN, 1.0, 23), [0.74, 0.7400001, 0.8, 0.82,
                                     np.nextafter(0.82, 1), 0.97, np.nextafter(0.97, 1), 0.999]]))
RE_GRID = np.logspace(-3, 2, 16)


@pytest.mark.parametrize("correction", list(drag.CORRECTIONS))
@pytest.mark.parametrize("law", list(drag.LAWS))
def test_cpp_law_and_correction_match_the_reference(law, correction):
    eps, re = (a.ravel() for a in np.meshgrid(EPS_GRID, RE_GRID))
    speed = re * MU / (RHO * D_P)
    angle = np.random.default_rng(7).uniform(0, 2 * np.pi, eps.size)
    slip = np.column_stack([speed * np.sin(angle), speed * np.cos(angle)])
    v = np.column_stack([np.full(eps.size, 0.1), np.full(eps.size, -0.2)])
    u = v + slip
    token = _token(law, correction)
    rows = "".join(f"{token} {D_P!r} {RHO!r} {MU!r} {float(a)!r} {float(b)!r} 0.0 {float(c)!r} {float(d)!r} 0.0 {float(e)!r}\n"
                   for (a, b), (c, d), e in zip(u, v, eps))
    got = _harness(rows)
    # the slip as the harness forms it, from the same u and v
    want = _choice(law, correction).force(u, v, eps, D_P, RHO, MU)
    np.testing.assert_allclose(got[:, :2], want, rtol=1e-12, atol=0,
                               err_msg=f"{token}: C++ against liggfoam.models.drag")
    np.testing.assert_allclose(got[:, 3], _choice(law, correction).correction_factor(eps), rtol=1e-12, atol=0)
    assert np.all(got[:, 2] == 0.0)


def test_zero_slip_gives_zero_force_for_every_law():
    rows = "".join(f"{law} {D_P!r} {RHO!r} {MU!r} 0.3 1.2 0.0 0.3 1.2 0.0 0.7\n" for law in drag.LAWS)
    assert np.all(_harness(rows)[:, :3] == 0.0)
    for law in drag.LAWS:
        assert np.all(drag.DragChoice(law).force(np.array([[0.3, 1.2]]), np.array([[0.3, 1.2]]), 0.7,
                                                 D_P, RHO, MU) == 0.0)


def test_beetstra_and_di_felice_in_their_limits():
    """Independent limits: Beetstra's F -> 1 (Stokes, 3 pi mu d U) for a lone
    sphere at small Re; Di Felice's exponent is 3.7 - 0.65 = 3.05 at Re = 10^1.5."""
    speed = 1e-9 * MU / (RHO * D_P)
    stokes = 3 * np.pi * MU * D_P
    assert drag.beetstra_law(speed, 1.0, D_P, RHO, MU) == pytest.approx(stokes, rel=1e-6)
    re = 10**1.5
    s = re * MU / (RHO * D_P * 0.6)
    f0 = np.pi / 8 * D_P**2 * (0.63 + 4.8 / np.sqrt(re)) ** 2 * RHO * 0.6**2 * s
    assert drag.di_felice_law(s, 0.6, D_P, RHO, MU) == pytest.approx(f0 * 0.6**-3.05, rel=1e-12)


# --- EMMS ---------------------------------------------------------------------------

def _published_omega(eps: float, branch: int) -> float:
    """Yang et al. (2003)'s omega, branch by branch as printed."""
    if branch == 1:
        return -0.5760 + 0.0214 / (4 * (eps - 0.7463) ** 2 + 0.0044)
    if branch == 2:
        return -0.0101 + 0.0038 / (4 * (eps - 0.7789) ** 2 + 0.0040)
    return -31.8295 + 32.8295 * eps


EMMS_POINTS = [(np.nextafter(0.74, 1), 1), (0.80, 1), (0.82, 1), (np.nextafter(0.82, 1), 2), (0.85, 2),
               (0.90, 2), (0.97, 2), (np.nextafter(0.97, 1), 3), (1.0, 3)]


def test_emms_omega_at_the_published_points():
    eps = np.array([e for e, _ in EMMS_POINTS])
    want = np.array([_published_omega(e, b) for e, b in EMMS_POINTS])
    np.testing.assert_allclose(drag.emms_omega(eps), want, rtol=1e-12)
    rows = "".join(f"wen-yu/emms {D_P!r} {RHO!r} {MU!r} 0.0 1.0 0.0 0.0 0.0 0.0 {float(e)!r}\n" for e in eps)
    h_cpp = _harness(rows)[:, 3]
    np.testing.assert_allclose(h_cpp / eps**2.65, want, rtol=1e-12)
    # at 0.74 and below the law's own drag (H = 1), as Yang et al. leave Ergun there
    assert drag.emms_correction(0.74) == 1.0 and drag.emms_correction(0.6) == 1.0
    # the jump at 0.82 as published (0.243 to 0.343), continuity at 0.97 within 2.1e-4
    assert drag.emms_omega(0.82) == pytest.approx(0.2431, abs=1e-4)
    assert drag.emms_omega(np.nextafter(0.82, 1)) == pytest.approx(0.3432, abs=1e-4)
    assert abs(drag.emms_omega(0.97) - drag.emms_omega(np.nextafter(0.97, 1))) < 2.1e-4
    assert drag.emms_omega(1.0) == pytest.approx(1.0, abs=1e-12)
    # omega / eps^-2.65 as physics.md quotes it (two figures)
    for e, ratio in ((0.80, 0.42), (0.85, 0.095), (0.90, 0.038), (0.95, 0.019)):
        assert drag.emms_correction(e) == pytest.approx(ratio, rel=0.03), e


def test_wen_yu_drag_alone_and_whole_force():
    """Wen & Yu's drag alone is Gidaspow's law above eps = 0.8 (the same
    beta, eps^-2.65) to round-off; their whole force (eps^-4.7, the older
    names' form) is it over eps^1.05. In a packed bed at eps = 0.45 and low
    Re the drag alone is 0.12 eps^-1.65 / (1 - eps) = 0.81 of Ergun's, the
    whole force 1.88 times it."""
    speed = np.array([1e-4, 0.01, 0.3, 2.0])
    for eps in (0.8, 0.85, 0.92, 0.99, 1.0):
        e = np.full(speed.shape, eps)
        alone = drag.wen_yu_law(speed, e, D_P, RHO, MU)
        np.testing.assert_allclose(drag.gidaspow_law(speed, e, D_P, RHO, MU), alone, rtol=1e-13)
        np.testing.assert_allclose(drag.wen_yu_total_law(speed, e, D_P, RHO, MU), alone / eps**1.05, rtol=1e-13)
    slow, eps = np.array([1e-6]), np.array([0.45])
    ergun = drag.gidaspow_law(slow, eps, D_P, RHO, MU)
    assert drag.wen_yu_law(slow, eps, D_P, RHO, MU) / ergun == pytest.approx(0.12 * 0.45**-1.65 / 0.55, rel=1e-4)
    assert drag.wen_yu_total_law(slow, eps, D_P, RHO, MU) / ergun == pytest.approx(1.88, rel=0.01)


def test_filtered_correction_on_this_grid():
    """At the riser's 250 um cells (filter (dx dy d_p)^(1/3) = 150 um, D = 0.195
    with v_t = 86.8 mm/s) the correction lies in 0.8-0.95 over the solid
    fractions of a dilute riser, and tends to 1 with the filter size."""
    p = PARAMETERS["filtered"]
    assert V_T == pytest.approx(0.0868, rel=2e-3)
    h = drag.filtered_correction(np.array([0.99, 0.95, 0.90, 0.80]), **p)
    assert np.all((h > 0.8) & (h < 0.95)), h
    assert drag.filtered_correction(0.9, 1e-9, V_T, 9.81) == pytest.approx(1.0, abs=1e-8)
    assert drag.filtered_correction(1.0, **p) == 1.0


# --- older names, older bytes -------------------------------------------------------

# sha256 of the final dump of _old_names_run() made with the toolkit before
# the family (when these names were the only drag models).
OLD_BYTES = {
    "pcdd": "55fa3f835aec7e465af4e7ab83d1d8fe4173dfcbac54d162ba09d8267ffc5823",
    "pcdd-wenyu": "ae9aaf1742a6f2d2cee10ad2459ede8a6558c43fd0beb26d34e0e7be9d423a68",
    "wenyu-cell": "fe83cf42b7580a0a20ba1783b5c2a7cfaf58dde0572a7732207fde4f1d21c646",
    "gidaspow-cell": "ce660539346ffa295af88cbb248b16470545df15a2098cf80f29b5812beb2ea4",
}


def _old_names_run(folder, drag_words: str) -> str:
    """300 particles with contacts, vdW, gravity and a gas file whose cells
    span eps_mf to 1, 1000 DEM steps (the neighbourhood every 8): the
    final dump's atom lines."""
    width, height, nx, ny = 2.5e-3, 6e-3, 10, 24
    x, y = k.random_packing(300, width, height, MAT.diameter, seed=4)
    dx, dy = width / nx, height / ny
    rows = []
    for j in range(ny):
        for i in range(nx):
            xc, yc = (i + .5) * dx, (j + .5) * dy
            rows.append(f"{float(0.3 * np.sin(900 * xc))!r} {float(1.7 + 0.4 * np.cos(500 * yc))!r} "
                        f"{float(-50.0 + 20 * np.sin(300 * xc))!r} {float(-900.0 + 100 * np.cos(700 * yc))!r} "
                        f"{0.45 + 0.55 * ((i * 7 + j * 3) % 11) / 10!r}")
    (folder / "gas.txt").write_text(f"# golden field\ngrid {nx} {ny} 0 {width!r} 0 {height!r}\n"
                                    + "\n".join(rows) + "\n")
    v = np.random.default_rng(8).normal(0, 0.5, (300, 2))
    script = (header(width, height, MAT)
              + "pair_style      hybrid/overlay gran model hooke/stiffness tangential history "
                f"vdw/hamaker 1e-20 h0 {k.H0!r} cutgap 2.7e-05\n"
              + "pair_coeff      * * gran\npair_coeff      * * vdw/hamaker\n"
              + "timestep        2.5e-7\n" + create_particles(x, y, MAT)
              + "".join(f"set             atom {i + 1} vx {float(v[i, 0])!r} vy {float(v[i, 1])!r}\n"
                        for i in range(300))
              + f"fix             drag all pcdd/drag {drag_words} gas file gas.txt every 8\n"
              + "fix             gravity all gravity 9.81 vector 0.0 -1.0 0.0\n"
              + "fix             integrate all nve/sphere\n" + pseudo_2d()
              + "run             1000\n"
              + "dump            d all custom 1 final.dump id x y vx vy f_drag[1] f_drag[2] f_drag[3] f_drag[4]\n"
              + 'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g"\n'
              + "run             0\n")
    run_liggghts(folder, script)
    return (folder / "final.dump").read_text().split("ITEM: ATOMS", 1)[1]


@pytest.mark.parametrize("name", list(drag.ALIASES))
def test_older_names_give_older_bytes(tmp_path, name):
    old = tmp_path / "old"
    old.mkdir()
    got = hashlib.sha256(_old_names_run(old, f"model {name}").encode()).hexdigest()
    assert got == OLD_BYTES[name], f"model {name}: the 1000-step dump differs from the one before the family"
    # and the same choice spelt as its parts
    new = tmp_path / "new"
    new.mkdir()
    parts = _old_names_run(new, drag.alias(name).liggghts_words())
    assert hashlib.sha256(parts.encode()).hexdigest() == OLD_BYTES[name]


# --- in LIGGGHTS: law x porosity, with each correction --------------------------------

@pytest.mark.parametrize("porosity", list(drag.POROSITIES))
@pytest.mark.parametrize("law", list(drag.LAWS))
def test_fix_pcdd_drag_applies_the_choice(tmp_path, law, porosity):
    """Particles far apart (eps_i of an isolated particle, about 0.9) moving
    with set velocities through a uniform gas of cell porosity 0.8: the
    per-particle drag of fix pcdd/drag against the reference (1e-10), with
    a correction that differs by law so that each meets both porosities."""
    correction = list(drag.CORRECTIONS)[(list(drag.LAWS).index(law) + len(porosity)) % len(drag.CORRECTIONS)]
    choice = _choice(law, correction, porosity)
    n, gas_u, cell_eps, lam = 12, np.array([0.3, 1.7]), 0.8, 1.0
    rng = np.random.default_rng(3)
    x = 0.6e-3 + 1.0e-3 * np.arange(n)
    y = np.full(n, 2.0e-3)
    v = rng.normal(0.0, 0.8, (n, 2))
    script = (header(13e-3, 4e-3, MAT)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + "timestep        2.5e-7\n" + create_particles(x, y, MAT)
              + "".join(f"set             atom {i + 1} vx {float(v[i, 0])!r} vy {float(v[i, 1])!r}\n" for i in range(n))
              + f"fix             drag all pcdd/drag {choice.liggghts_words()} lambda {lam} "
                f"gas uniform {float(gas_u[0])!r} {float(gas_u[1])!r} 0.0 0.0 eps {cell_eps}\n"
              + "dump            d all custom 1 drag.dump id f_drag[2] f_drag[3] vx vy\n"
              + 'dump_modify     d sort id format "%d %.17g %.17g %.17g %.17g"\n'
              + "run             0\n")
    text = run_liggghts(tmp_path, script)
    assert f"fix pcdd/drag: drag law {law} porosity {porosity} correction {correction}" in text
    rows = dump_per_atom(tmp_path, "drag.dump")
    eps_i = k.pcdd_porosity(x, y, MAT.diameter, 2.5 * MAT.diameter, lam)
    eps = np.full(n, cell_eps) if porosity == "cell" else eps_i
    want = choice.force(np.tile(gas_u, (n, 1)), rows[:, 3:5], eps, MAT.diameter, RHO, MU)
    np.testing.assert_allclose(rows[:, 1:3], want, rtol=1e-10)


@pytest.mark.parametrize("words, message", [
    ("law stokes", f"unknown law 'stokes' (known: {', '.join(drag.LAWS)})"),
    ("porosity mean", "porosity must be pcdd, cell, got 'mean'"),
    ("correction filtered filter_size 1e-4", "correction filtered needs terminal_velocity, gravity"),
    ("correction constant factor x", "correction constant: factor needs a number"),
    ("model pcdd law wen-yu", "'model' is an older name of a whole drag choice"),
    ("model ergun", "unknown model 'ergun' (known: pcdd, pcdd-wenyu, wenyu-cell, gidaspow-cell"),
])
def test_a_bad_choice_is_named(tmp_path, words, message):
    script = (header(2e-3, 2e-3, MAT) + "pair_style      gran model hooke/stiffness tangential history\n"
              + "pair_coeff      * *\n" + create_particles([1e-3], [1e-3], MAT)
              + f"fix             drag all pcdd/drag {words} lambda 1.0 gas uniform 0.0 1.0 0.0 0.0\nrun 0\n")
    assert message in run_liggghts(tmp_path, script, expect_failure=True)


def test_an_older_run_loads_with_its_choice(tmp_path):
    """A run folder whose inputs.json names its drag by an older name (every
    run made before the family) loads as the choice it stands for, the same
    inputs as the parts spelt out (so a complete run of them is recognised);
    a case that gives an older name and a conflicting part is refused."""
    import json
    from dataclasses import asdict
    from liggfoam.runs import run_outputs
    from liggfoam.inputs.case import RunCase
    (tmp_path / "inputs.json").write_text(json.dumps({"drag_model": "wenyu-cell", "seed": 3, "outlet_wait": 50,
                                                      "pressure_solver": "auto"}))
    case = run_outputs.load_inputs(tmp_path)
    assert (case.drag_law, case.drag_porosity, case.drag_correction, case.drag_model) == (
        "wen-yu-total", "cell", "none", "")
    # (and, made before the series file and the table of gas steps, its
    # text outputs and the gas's whole log every step)
    assert asdict(case) == asdict(RunCase(drag_law="wen-yu-total", drag_porosity="cell", seed=3, dump_format="text",
                                          gas_log_every=1))
    clash = RunCase(drag_model="pcdd", drag_law="beetstra")
    assert any("drag_model: 'pcdd' is an older name" in p and "drag_law = 'beetstra'" in p for p in clash.problems())
