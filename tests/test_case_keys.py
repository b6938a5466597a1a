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
    return dem, case.gas_case().dictionary()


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
    """Every key the table sends to the gas reaches the gas case under its
    name there (GAS_CASE_NAMES), with its value; the gas case's other fields
    are the standalone case's own (its particles' source, solver settings a
    coupled run leaves at their defaults) and the pressure tolerance."""
    from liggfoam.inputs.case import COUPLED_P_TOLERANCE, GAS_CASE_NAMES
    from liggfoam.inputs.foam_case import GasCase

    case = RunCase(**BASE)
    gas = case.gas_case()
    gas_keys = [f.name for f in dataclasses.fields(RunCase) if "gas" in f.metadata["goes_to"]]
    fed = {GAS_CASE_NAMES.get(k, k): k for k in gas_keys}
    for name, key in fed.items():
        if key not in ("end_time", "checkpoint_every"):  # whole steps, exchanges
            assert getattr(gas, name) == getattr(case, key), key
    assert gas.checkpoint_every == case.checkpoint_exchanges and gas.p_tolerance == COUPLED_P_TOLERANCE
    own = {f.name for f in dataclasses.fields(GasCase)} - set(fed) - {"p_tolerance"}
    assert own == {"particle_source", "particle_file", "particle_directory", "n_correctors", "probe_bins"}
