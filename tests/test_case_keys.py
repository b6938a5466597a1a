"""The key table (inputs/case.py) says where each key goes; the generated
inputs follow it. Every key set to another valid value changes the
LIGGGHTS input if and only if the table sends it to the DEM, and the gas
case's system/caseParameters if and only if it sends it to the gas; a
launcher's or a statistics' key changes neither. A key the generators stop
writing (or start writing unannounced) fails here; with
tests/test_gas_dictionary_keys.py (every dictionary entry read, without a
default of the solver's own) no value of the table falls back to another
default on the way to the codes."""

from __future__ import annotations

import dataclasses

import pytest

from liggfoam.inputs.case import DEM, DEM_AND_GAS, GAS, LAUNCHER, POST, RunCase
from liggfoam.inputs.foam_case import gas_case_of

#: A small riser whose inputs are quick to generate.
BASE = dict(n_particles=50, height=4e-3, ny=16, probe_height=2e-3)
#: Another valid value for keys whose default +10 % (or + 1, or the other
#: word) is not one, and the keys a key needs beside it to matter.
OTHER = {"name": "other", "riser": "periodic", "packing": "lattice", "drag_law": "wen-yu", "drag_porosity": "cell",
         "drag_correction": "constant", "drag_model": "wenyu-cell", "mirror": "none", "coupling_weights": "bilinear",
         "drag_coupling": "explicit", "continuity_volume": "mapped", "pressure_solver": "PCG",
         "pseudo_2d": "consistent", "momentum_coupling": "one-way", "feed_mode": "rate", "dump_format": "text",
         "mpi_launcher": "srun", "coupling_schedule": "overlapped", "cfd_dt": 4e-6, "dem_dt": 1.25e-7,
         "thermo_every": 1600, "checkpoint_every": 0.001, "end_time": 0.01, "nx": 8, "ny": 20, "n_particles": 60,
         "dump_every": 1600, "cfd_write_every": 200, "solid_fraction": 0.1, "packing_height": 3e-3,
         "packing_bottom": 1e-4, "vdw_cutgap": 2e-5, "pcdd_lambda": 0.9, "feed_zone_height": 2e-3,
         "inlet_ramp_start": 0.001, "inlet_ramp_time": 0.001, "drag_filter_size": 1e-4,
         "drag_correction_factor": 0.5, "budget_dilute_eps": 0.96, "feed_velocity": 0.1}
CONTEXT = {"drag_correction_factor": {"drag_correction": "constant"},
           "drag_filter_size": {"drag_correction": "filtered"},
           # a periodic riser's inventory follows from its solid fraction: case 1's riser
           "riser": {"n_particles": RunCase.n_particles, "height": RunCase.height, "ny": RunCase.ny,
                     "probe_height": RunCase.probe_height},
           "solid_fraction": {"riser": "periodic", "n_particles": RunCase.n_particles},
           "feed_rate": {"feed_mode": "rate"},
           "feed_target": {"feed_mode": "rate"}}


def other_value(key, value):
    if key in OTHER:
        return OTHER[key]
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value * 1.1 if value else 0.01
    raise AssertionError(f"{key}: give it another value in OTHER")


def generated(case: RunCase) -> tuple[str, str]:
    """The LIGGGHTS input without its comments, and the gas dictionary."""
    dem = "\n".join(line for line in case.liggghts_input("unix:run/dem.sock").splitlines()
                    if not line.lstrip().startswith("#"))
    return dem, gas_case_of(case).dictionary()


def test_every_key_has_a_destination():
    for f in dataclasses.fields(RunCase):
        assert f.metadata["goes_to"] in (DEM, GAS, DEM_AND_GAS, LAUNCHER, POST), f.name


@pytest.mark.parametrize("key", [f.name for f in dataclasses.fields(RunCase)])
def test_a_key_reaches_the_inputs_the_table_names(key):
    goes_to = RunCase.__dataclass_fields__[key].metadata["goes_to"]
    given = {**BASE, **CONTEXT.get(key, {})}
    base = RunCase(**given)
    assert base.problems() == []
    changed = RunCase(**{**given, key: other_value(key, getattr(base, key))})
    assert changed.problems() == [], (key, changed.problems())
    (dem, gas), (dem2, gas2) = generated(base), generated(changed)
    for name, before, after, side in (("the LIGGGHTS input", dem, dem2, "dem"),
                                      ("the gas dictionary", gas, gas2, "gas")):
        follows = before != after
        assert follows == (side in goes_to), (f"{key} goes to {goes_to}, yet {name} "
                                              f"{'follows' if follows else 'ignores'} it")


def test_the_gas_case_is_fed_by_the_table():
    """Every key the table sends to the gas is a field of the gas case under
    its own name, with the table's default, unit, rule and meaning, and takes
    the run's value; the gas case's other fields are its own (a standalone
    case's particles, solver settings a coupled run leaves at their
    defaults, the checkpoint interval in exchanges)."""
    from liggfoam.inputs.foam_case import COUPLED_P_TOLERANCE, GasCase

    case = RunCase(**{**BASE, "checkpoint_every": 4e-6})
    gas = gas_case_of(case)
    table = {f.name: f for f in dataclasses.fields(RunCase)}
    gas_keys = [name for name, f in table.items() if "gas" in f.metadata["goes_to"]]
    held = {f.name: f for f in dataclasses.fields(GasCase)}
    for key in gas_keys:
        if key == "checkpoint_every":  # seconds in the case, exchanges in the solver
            assert key not in held and gas.checkpoint_exchanges == case.checkpoint_exchanges == 2
            continue
        assert held[key].default == table[key].default and held[key].metadata == table[key].metadata, key
        if key != "end_time":  # whole CFD steps
            assert getattr(gas, key) == getattr(case, key), key
    assert gas.p_tolerance == COUPLED_P_TOLERANCE
    own = set(held) - set(gas_keys)
    assert own == {"particle_source", "particle_file", "particle_directory", "n_correctors", "probe_bins",
                   "p_tolerance", "checkpoint_exchanges"}


def test_the_dictionary_names_follow_one_rule():
    """Each gas-case field is the dictionary entry its name gives by
    foam_name, but for the few DERIVED_ENTRIES stand in for; a choice's
    word is spelt by the same rule."""
    from liggfoam.inputs import foam_case

    gas = gas_case_of(RunCase(**{**BASE, "drag_coupling": "semi-implicit", "momentum_coupling": "one-way"}))
    written = dict(line.rstrip(";").split(None, 1) for line in gas.dictionary().splitlines())
    stood_in_for = {field for field, _ in foam_case.DERIVED_ENTRIES.values() if field}
    expected = [foam_case.foam_name(f.name) for f in dataclasses.fields(gas) if f.name not in stood_in_for]
    assert list(written) == expected + list(foam_case.DERIVED_ENTRIES)
    assert written["cfdWriteEvery"] == str(gas.cfd_write_every) and written["demDt"] == repr(gas.dem_dt)
    assert written["dragCoupling"] == "semiImplicit" and written["momentumCoupling"] == "oneWay"
    assert written["pseudo2d"] == "study" and written["particleFile"] == '"constant/particles"'
    assert float(written["gravityY"]) == -gas.gravity


def test_the_case_checks_apply_each_keys_rule_from_the_table():
    """Each key's default is a value its rule takes, and a value it does not
    take (a word for a number, a number for a word, an unknown word) makes
    the case's checks refuse that key with the rule's phrase: the ranges
    and words live in the table alone."""
    for f in dataclasses.fields(RunCase):
        allowed = f.metadata["allowed"]
        assert allowed.problems(f.name, f.default) == [], f.name
        bad = "nosuch" if allowed.choices else (1.5 if f.type == "str" else "x")
        problems = RunCase(**{**BASE, f.name: bad}).problems()
        assert f"{f.name}: must be {allowed.phrase}, got {bad!r}" in problems, (f.name, problems)


def test_a_retired_word_is_refused_with_why_it_went():
    from liggfoam.inputs import gas_options

    problems = RunCase(**{**BASE, "coupling_weights": "wallNodes"}).problems()
    assert problems == [f"coupling_weights: wallNodes: {gas_options.RETIRED_COUPLING_WEIGHTS['wallNodes']}"]
