"""What the subcommands share: --set parsing, printing, a folder one may
not write in, whole-number arguments."""

from __future__ import annotations

import argparse
import contextlib
import errno
import sys
from dataclasses import fields
from pathlib import Path

from ..base.errors import CaseError
from ..inputs import foam_case


def parse_assignments(pairs: list[str], schema=foam_case.GasCase) -> dict:
    """'key=value' strings to a mapping typed like the fields of ``schema``
    (unknown keys are passed on as numbers for the case's own check)."""
    types = {f.name: f.type for f in fields(schema)}
    out, errors = {}, []
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            errors.append(f"{pair!r}: expected key=value")
            continue
        kind = types.get(key)
        if kind in (str, "str"):
            out[key] = value
            continue
        if kind in (bool, "bool"):
            # TOML's spelling, and Python's (a batch passes its values on as text)
            words = {"true": True, "false": False}
            if value.lower() in words:
                out[key] = words[value.lower()]
            else:
                errors.append(f"{key}: {value!r} is not true or false")
            continue
        try:
            out[key] = int(value) if kind in (int, "int") else float(value)
        except ValueError:
            errors.append(f"{key}: {value!r} is not a number")
    if errors:
        raise CaseError.listing("--set", errors)
    return out


def echo(*args, **kwargs):
    print(*args, **kwargs)
    sys.stdout.flush()

echo.prints_to_stdout = True  # the launcher may draw its progress bar there


@contextlib.contextmanager
def written_into(folder: Path):
    """A folder one may not write in is the user's input: exit 2 saying so."""
    try:
        yield
    except PermissionError as error:
        raise CaseError(f"{error.filename or folder}: no permission to write there "
                                  "(--out writes elsewhere)") from None
    except OSError as error:
        if error.errno != errno.EROFS:
            raise
        raise CaseError(f"{error.filename or folder}: a read-only file system "
                                  "(--out writes elsewhere)") from None


def statistics(pairs: list[str]) -> dict:
    """--set of post and report: the statistics' keys only."""
    from ..inputs.case import RunCase
    return parse_assignments(pairs, RunCase)


def whole_number(minimum: int):
    """An argparse type: a whole number >= minimum (bad values exit 2 with the reason)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be a whole number >= {minimum}, got {value}")
        return value
    return parse
