"""`liggfoam new` and `liggfoam keys --schema`, from RunCase's key table: a
new case file reads back as the case it was written from (every key of
RunCase listed, the source's set, the others commented at their defaults);
it never replaces a case file without --force (exit 2, the file kept); the
JSON Schema accepts every case the toolkit has and rejects an unknown key,
a word that is no choice and a string for a number."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import tomllib

import jsonschema
import pytest

from liggfoam.base import paths
from liggfoam.inputs.case import RunCase, load_case

LIGGFOAM = paths.ROOT / ".venv" / "bin" / "liggfoam"
CASES = sorted(p.parent for p in paths.CASES.rglob("case.toml"))


def _cli(*args):
    return subprocess.run([str(LIGGFOAM), *map(str, args)], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("source", [None, "case1", "periodic", str(paths.CASES / "verification" / "plug")])
def test_a_new_case_reads_back_as_its_source(tmp_path, source):
    target = tmp_path / "mine"
    result = _cli("new", target, *(["--from", source] if source else []))
    assert result.returncode == 0, result.stderr
    text = (target / "case.toml").read_text()
    expected = RunCase() if source is None else load_case(paths.CASES / source if "/" not in source else source)
    assert load_case(target) == dataclasses.replace(expected, name="mine")
    # every key is there, set or commented out, with its unit above it
    keys = [f.name for f in dataclasses.fields(RunCase)]
    for key in keys:
        assert f"\n{key} = " in text or f"\n# {key} = " in text, key
    assert text.count("\n# [") == len(keys)
    if source is None:  # nothing set but the name: the defaults keep following the toolkit's
        assert set(tomllib.loads(text)) == {"name"}


def test_new_never_replaces_a_case_file_without_force(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "case.toml").write_text("inlet_velocity = 2.1\n")
    result = _cli("new", target)
    assert result.returncode == 2 and "already there" in result.stderr and result.stderr.count("\n") == 1
    assert (target / "case.toml").read_text() == "inlet_velocity = 2.1\n"
    assert _cli("new", target, "--force").returncode == 0
    assert load_case(target) == RunCase(name="mine")
    result = _cli("new", tmp_path / "other", "--from", "no-such-case")
    assert result.returncode == 2 and "no-such-case" in result.stderr and not (tmp_path / "other").exists()


def test_the_schema_accepts_every_case_and_rejects_bad_ones():
    result = _cli("keys", "--schema")
    assert result.returncode == 0
    schema = json.loads(result.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    assert set(schema["properties"]) == {f.name for f in dataclasses.fields(RunCase)}
    for case in CASES:
        with open(case / "case.toml", "rb") as f:
            values = tomllib.load(f)
        assert not list(validator.iter_errors(values)), case
    assert schema["properties"]["drag_law"]["enum"][0] == "study"
    for bad in ({"inlet_velocty": 1.7}, {"drag_law": "stokes"}, {"hamaker": "1e-20"}, {"nx": 10.5}):
        assert list(validator.iter_errors(bad)), bad
