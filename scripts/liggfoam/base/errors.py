"""The errors the toolkit's layers share: bad input, found before anything
is written (the command line prints its one line and exits with status 2),
and a disk without room for a run."""

from __future__ import annotations


class CaseError(ValueError):
    """A case parameter set that cannot run; the message lists every problem."""

    @classmethod
    def listing(cls, where, problems: list[str]) -> "CaseError":
        """One line for one problem ('WHERE: key: reason'); for several, a
        line saying how many, then one indented line each."""
        if len(problems) == 1:
            return cls(f"{where}: {problems[0]}")
        return cls(f"{where}: {len(problems)} problems:\n  " + "\n  ".join(problems))


class DiskSpaceError(OSError):
    """The disk has no room for the run (found before it starts)."""
