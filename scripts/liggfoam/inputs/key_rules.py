"""What value a case key takes: each key of the key table (case.RunCase) names
one of these rules. The rule checks a value on its own and says what it
takes in one phrase: `liggfoam keys` prints the phrase, the case checks
refuse a value with it, the case file's JSON Schema gets its bounds.
Relations between keys (steps that fit each other, a probe inside the
riser) are the case checks' own."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field


def is_number(value) -> bool:
    """A finite number (true and false are not numbers, though Python counts them as 1 and 0)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def is_whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass(frozen=True)
class Allowed:
    """A rule: ``phrase`` says what it takes ("a number > 0"), ``takes`` checks
    a value, ``choices`` are the words of a choice, ``retired`` the words a
    key took once with why they went, ``schema`` the JSON Schema bounds."""

    phrase: str
    takes: Callable[[object], bool]
    choices: tuple[str, ...] | None = None
    retired: dict[str, str] = field(default_factory=dict)
    schema: dict = field(default_factory=dict)

    def problems(self, key: str, value) -> list[str]:
        """'key: ...' for a value the rule does not take; [] for one it takes."""
        if isinstance(value, str) and value in self.retired:
            return [f"{key}: {value}: {self.retired[value]}"]
        if self.takes(value):
            return []
        return [f"{key}: must be {self.phrase}, got {value!r}"]


POSITIVE = Allowed("a positive number", lambda v: is_number(v) and v > 0, schema={"exclusiveMinimum": 0})
FINITE = Allowed("a finite number", is_number)
WHOLE_POSITIVE = Allowed("a whole number >= 1", lambda v: is_whole(v) and v >= 1, schema={"minimum": 1})
FRACTION = Allowed("a number in (0, 1)", lambda v: is_number(v) and 0 < v < 1,
                   schema={"exclusiveMinimum": 0, "exclusiveMaximum": 1})
SWITCH = Allowed("true or false", lambda v: isinstance(v, bool))
TEXT = Allowed("text", lambda v: isinstance(v, str))


def whole_or_zero(zero: str) -> Allowed:
    """A whole number >= 0; ``zero``: what 0 means."""
    return Allowed(f"a whole number >= 0 (0: {zero})", lambda v: is_whole(v) and v >= 0, schema={"minimum": 0})


def at_least_zero(zero: str | None = None) -> Allowed:
    """A number >= 0; ``zero``: what 0 means, if it means something."""
    return Allowed("a number >= 0" + (f" (0: {zero})" if zero else ""), lambda v: is_number(v) and v >= 0,
                   schema={"minimum": 0})


def negative_for(default: str) -> Allowed:
    """Any number, a negative one standing for ``default``."""
    return Allowed(f"a number (< 0: {default})", is_number)


def nonzero_for(default: str) -> Allowed:
    """A number other than 0, a negative one standing for ``default``."""
    return Allowed(f"a number other than 0 (< 0: {default})", lambda v: is_number(v) and v != 0)


def up_to_one() -> Allowed:
    """A number in (0, 1] (a coefficient of restitution)."""
    return Allowed("a number in (0, 1]", lambda v: is_number(v) and 0 < v <= 1,
                   schema={"exclusiveMinimum": 0, "maximum": 1})


def one_of(choices, retired: dict[str, str] | None = None) -> Allowed:
    """One of the words ``choices`` (a tuple, or a mapping's keys)."""
    words = tuple(choices)
    return Allowed("one of " + ", ".join(repr(w) if w == "" else w for w in words), lambda v: v in words,
                   choices=words, retired=dict(retired or {}))
