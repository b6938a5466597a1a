"""Case files (case.toml, scripts/liggfoam/inputs/case.py): every bad value is
rejected before a run starts, with a message naming the key; several bad
values are reported at once; the paper's case files are valid."""

from __future__ import annotations

import pytest

from liggfoam.base import paths
from liggfoam.inputs.case import load_case
from liggfoam.base.errors import CaseError

BAD = [
    ("width = -1.0", "width"),
    ("height = 0.0", "height"),
    ("nx = 0", "nx"),
    ("ny = 2.5", "ny"),
    ("diameter = -5.4e-5", "diameter"),
    ('density = "heavy"', "density"),
    ("kn = -10.0", "kn"),
    ("restitution = 1.5", "restitution"),
    ("friction = -0.1", "friction"),
    ("n_particles = 0", "n_particles"),
    ("n_particles = 200000", "n_particles"),          # do not fit in the riser
    ("hamaker = -1e-20", "hamaker"),
    ("vdw_h0 = 0.0", "vdw_h0"),
    ("vdw_h0 = 3e-5", "vdw_h0"),                      # beyond the cut-off gap d_p / 2
    ('drag_model = "ergun"', "drag_model"),
    ("eps_min = 1.2", "eps_min"),
    ("inlet_velocity = nan", "inlet_velocity"),
    ("dem_dt = 0.0", "dem_dt"),
    ("cfd_dt = 3.1e-6", "cfd_dt"),                    # not a whole number of DEM steps
    ("dem_dt = 1e-5", "cfd_dt"),                      # a DEM step longer than the CFD step (no exchange interval)
    ("end_time = 3.1e-6", "end_time"),                # not a whole number of CFD steps
    ('feed_mode = "drip"', "feed_mode"),
    ('coupling_schedule = "async"', "coupling_schedule"),
    ("max_courant = 0", "max_courant"),
    ("checkpoint_every = 3.1e-6", "checkpoint_every"),
    ("max_overlap = -0.1", "max_overlap"),
    ('feed_mode = "rate"\nfeed_target = 100', "feed_target"),
    ("thermo_every = 7", "thermo_every"),             # not a multiple of the interval
    ("cfd_ranks = 500", "cfd_ranks"),                 # more ranks than cell rows
    ("packing_height = 1.0", "packing_height"),       # above the riser
    ("feed_zone_height = 1e-6", "feed_zone_height"),  # lower than a particle
    ("inlet_velocty = 1.7", "inlet_velocty"),         # unknown key
    ("dem_dt = 2e-6", "dem_dt"),                      # under 10 steps per contact
    ("timeout = 0.0", "timeout"),
    ("probe_height = 0.05", "probe_height"),          # above the riser
    ("probe_every = -1", "probe_every"),
    ("feed_velocity = inf", "feed_velocity"),
    ("seed = 0", "seed"),
    ("dump_every = -8", "dump_every"),
    ("outlet_wait = -1", "outlet_wait"),
    ("outlet_wait = 2.5", "outlet_wait"),
    ('momentum_coupling = "none"', "momentum_coupling"),
    ("rolling_friction = -0.1", "rolling_friction"),
    ("inlet_ramp_time = -0.1", "inlet_ramp_time"),
    ("inlet_ramp_start = nan", "inlet_ramp_start"),
    ("pcdd_lambda = 0.0", "pcdd_lambda"),
    ("packing_bottom = -1e-3", "packing_bottom"),
    ("packing_height = 5e-3\npacking_bottom = 4.99e-3", "packing_bottom"),  # band thinner than a particle
]


def _problems(error: CaseError, toml) -> list[str]:
    """The problem lines of a case error: 'PATH: key: reason', or 'PATH: N
    problems:' and one indented line each (then, for unknown keys, the known)."""
    lines = [line for line in str(error).splitlines() if not line.startswith("known keys: ")]
    assert lines[0].startswith(f"{toml}: ")
    if len(lines) == 1:
        return [lines[0][len(f"{toml}: "):]]
    return [line.strip() for line in lines[1:]]


@pytest.mark.parametrize("text, key", BAD, ids=[k for _, k in BAD])
def test_bad_value_is_rejected_naming_the_key(tmp_path, text, key):
    (tmp_path / "case.toml").write_text(text + "\n")
    with pytest.raises(CaseError) as info:
        load_case(tmp_path)
    assert any(line.startswith(key + ":") for line in _problems(info.value, tmp_path / "case.toml")), str(info.value)


def test_every_problem_at_once(tmp_path):
    (tmp_path / "case.toml").write_text('nx = 0\nrestitution = 2.0\ndrag_model = "x"\ntimeout = -1.0\n')
    with pytest.raises(CaseError) as info:
        load_case(tmp_path)
    keys = {line.split(":")[0] + ":" for line in _problems(info.value, tmp_path / "case.toml")}
    assert {"nx:", "restitution:", "drag_model:", "timeout:"} <= keys


@pytest.mark.parametrize("text, where", [("nx = 4\nnx = 5\n", "line 2"), ("width = 2.5e-3 m\n", "line 1")])
def test_a_case_file_that_is_not_toml_is_named_with_the_line(tmp_path, text, where):
    (tmp_path / "case.toml").write_text(text)
    with pytest.raises(CaseError) as info:
        load_case(tmp_path)
    message = str(info.value)
    assert message.startswith(f"{tmp_path / 'case.toml'}: not valid TOML") and where in message
    assert "\n" not in message


@pytest.mark.parametrize("name", ["case1", "case2", "case3", "demo", "smoke", "verification/settling",
                                  "verification/packed_bed", "verification/fluidization"])
def test_shipped_cases_are_valid(name):
    case = load_case(paths.CASES / name)
    assert case.name == name.split("/")[-1]
    if name in ("case1", "case2", "case3"):
        assert case.end_time == 0.625 and case.n_particles == 8230
        assert case.inlet_velocity == {"case1": 1.7, "case2": 2.1, "case3": 3.0}[name]
        assert case.feed_mode == ("refill" if name == "case1" else "rate")


def test_a_run_made_before_an_input_existed_keeps_how_it_ran(tmp_path):
    """inputs.json of a run made before `outlet_wait` and `pressure_solver`
    existed: loaded with the values it ran with (removal at the next step,
    PCG), not today's defaults, so that a resume continues it as made."""
    import dataclasses
    import json

    from liggfoam.runs import run_outputs
    from liggfoam.inputs.case import RunCase

    values = dataclasses.asdict(RunCase())
    for key in ("outlet_wait", "pressure_solver"):
        del values[key]
    (tmp_path / "inputs.json").write_text(json.dumps(values))
    case = run_outputs.load_inputs(tmp_path)
    assert case.outlet_wait == 0 and case.pressure_solver == "PCG"
    assert RunCase().outlet_wait == 50 and RunCase().pressure_solver == "auto"


def test_the_dem_input_gives_both_vdw_styles_the_cases_h0():
    """H0 is the material's (the study's table): a case key the generated
    input passes to pair vdw/hamaker and fix wall/vdw, which have no value
    of their own."""
    import dataclasses

    from liggfoam.models import kernels
    from liggfoam.inputs import dem_input
    from liggfoam.inputs.case import RunCase

    small = dict(n_particles=50, height=4e-3, ny=16)
    assert RunCase().vdw_h0 == kernels.H0
    for h0 in (kernels.H0, 1.6e-9):
        text = dem_input.new_run(dataclasses.replace(RunCase(**small), vdw_h0=h0), "localhost:1")
        pair = next(line for line in text.splitlines() if line.startswith("pair_style"))
        wall = next(line for line in text.splitlines() if "wall/vdw" in line)
        assert f" h0 {h0!r} " in pair and f" h0 {h0!r} " in wall


def test_a_run_made_with_a_retired_scheme_is_refused_naming_it(tmp_path):
    """The older coupling-weight scheme wallNodes is retired: resuming a run
    made with it stops before anything is written, one line naming it."""
    import dataclasses
    import json
    import subprocess

    from liggfoam.inputs.case import RunCase

    values = dataclasses.asdict(RunCase(name="old"))
    values["coupling_weights"] = "wallNodes"
    (tmp_path / "inputs.json").write_text(json.dumps(values))
    before = sorted(p.name for p in tmp_path.iterdir())
    result = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "run", "--resume", str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "coupling_weights: wallNodes:" in lines[0] and "retired" in lines[0], result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before
