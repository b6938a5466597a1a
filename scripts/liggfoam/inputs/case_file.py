"""A new case file and the case file's schema, both from RunCase's key table
(each key's type, unit, default, the values it takes and meaning): `liggfoam new CASE_DIR [--from CASE]` and
`liggfoam keys --schema`.

The case.toml `new` writes sets what its source case sets (the keys of its
case.toml and its name) and lists every other key commented out at its
default, each with a comment line of its unit, default and meaning: a user
uncomments what they change, and the defaults they leave keep following
the toolkit's.
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import MISSING, fields
from pathlib import Path

from ..base.atomic_files import write_text
from .case import RunCase, load_case

_JSON_TYPES = {"float": "number", "int": "integer", "str": "string", "bool": "boolean"}


def key_table() -> list[dict]:
    """name, type (a TOML/JSON type word), where it goes (dem, gas, launcher,
    post), unit, default, meaning, what values it takes (a phrase, its JSON
    Schema bounds and the words of a choice, or None), of every case key,
    in RunCase's order."""
    return [{"name": f.name, "type": _JSON_TYPES[str(f.type)], "goes_to": list(f.metadata["goes_to"]),
             "unit": f.metadata["unit"], "default": f.default if f.default is not MISSING else None,
             "meaning": f.metadata["meaning"], "allowed": f.metadata["allowed"].phrase,
             "bounds": dict(f.metadata["allowed"].schema), "choices": f.metadata["allowed"].choices}
            for f in fields(RunCase)]


def toml_value(value) -> str:
    """A Python value as TOML (strings as basic strings; floats keep their repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r}: TOML's inf and nan are no case input")
        text = repr(value)
        return text if any(c in text for c in ".en") else text + ".0"
    if isinstance(value, int):
        return str(value)
    return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's


def case_text(name: str, values: dict, source: str) -> str:
    """The case.toml of a case named ``name`` that sets ``values``."""
    lines = [f"# A liggfoam case (written by liggfoam new from {source}). Every key is listed:",
             "# those set are this case's, the others are commented out at their defaults;",
             "# each has its unit, default and meaning above it (liggfoam keys lists them).", ""]
    for key in key_table():
        default = key["default"]
        about = f"[{key['unit']}] default {toml_value(default)}: {key['meaning']} (takes {key['allowed']})"
        lines.append(f"# {about}")
        value = name if key["name"] == "name" else values.get(key["name"], default)
        set_here = key["name"] == "name" or key["name"] in values
        lines.append(f"{'' if set_here else '# '}{key['name']} = {toml_value(value)}")
    return "\n".join(lines) + "\n"


def source_values(source: str | None) -> tuple[dict, str]:
    """The keys a source case sets (a case folder or its case.toml, or the
    name of one of the toolkit's cases), checked; {} for none: the defaults."""
    if source is None:
        return {}, "the defaults (the study's case 1)"
    from ..base import paths
    path = Path(source)
    if not path.exists() and (paths.CASES / source).is_dir():
        path = paths.CASES / source
    load_case(path)  # every problem of the source, before anything is written
    toml = path / "case.toml" if path.is_dir() else path
    with open(toml, "rb") as f:
        values = tomllib.load(f)
    values.pop("name", None)
    return values, str(source)


def write_new_case(case_dir: Path, source: str | None = None, force: bool = False) -> Path:
    """CASE_DIR/case.toml from ``source`` (see source_values); refuses to
    replace a case.toml without ``force``. Returns its path."""
    case_dir = Path(case_dir)
    target = case_dir / "case.toml"
    if target.exists() and not force:
        raise FileExistsError(f"{target}: a case file is already there (--force replaces it)")
    values, origin = source_values(source)
    name = case_dir.resolve().name
    text = case_text(name, values, origin)
    written = tomllib.loads(text)  # the file reads back as the case it stands for
    if RunCase(**written) != RunCase(**{**values, "name": name}):
        raise RuntimeError("liggfoam new: the written case.toml does not read back as its source")
    case_dir.mkdir(parents=True, exist_ok=True)
    return write_text(target, text)


def json_schema() -> dict:
    """A JSON Schema (draft 2020-12) of case.toml, for editors that check
    TOML against one (Taplo, Even Better TOML: a `#:schema PATH` first line)."""
    properties = {}
    for key in key_table():
        prop = {"type": key["type"], "default": key["default"],
                "description": f"{key['meaning']} [{key['unit']}]"}
        if key["type"] == "number":
            prop["type"] = ["number", "integer"]  # TOML's 1 for 1.0
        prop.update(key["bounds"])
        if key["choices"]:
            prop["enum"] = list(key["choices"])
        properties[key["name"]] = prop
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "liggfoam case.toml",
            "description": "The inputs of a liggfoam run (liggfoam keys); every key optional, its default the "
                           "study's case 1.",
            "type": "object", "properties": properties, "additionalProperties": False}


def schema_text() -> str:
    return json.dumps(json_schema(), indent=1) + "\n"

