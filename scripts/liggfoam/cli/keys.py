"""liggfoam keys: every case key from the key table, and the drag family."""

from __future__ import annotations

import argparse
import sys


def add(sub) -> None:
    parser = sub.add_parser("keys", help="every case key with where it goes, its unit, default, the values it takes and its meaning",
                            description="The keys a case.toml (or --set) may give, from the one place their "
                                        "defaults live (scripts/liggfoam/inputs/case.py).")
    parser.add_argument("--schema", action="store_true",
                        help="print a JSON Schema of case.toml instead (for editors that check TOML against one)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from ..inputs import case_file
    if args.schema:
        sys.stdout.write(case_file.schema_text())
        return 0
    heads = ("key", "goes to", "unit", "default", "takes")
    rows = [(k["name"], "+".join(k["goes_to"]), k["unit"], repr(k["default"]), k["allowed"], k["meaning"])
            for k in case_file.key_table()]
    widths = [max(len(r[k]) for r in rows + [heads]) for k in range(len(heads))]
    print("  ".join(h.ljust(w) for h, w in zip(heads, widths)) + "  meaning")
    for row in rows:
        print("  ".join(v.ljust(w) for v, w in zip(row[:-1], widths)) + "  " + row[-1])
    print("\n" + _drag_family())
    return 0


def _drag_family() -> str:
    """The drag choices (drag_law x drag_porosity x drag_correction) and their parameters."""
    from ..models import drag
    width = max(len(name) for name in (*drag.LAWS, *drag.POROSITIES, *drag.CORRECTIONS))
    lines = ["drag choices (docs/physics.md 3.2a):", "  drag_law:"]
    lines += [f"    {name:<{width}} {law.meaning}" for name, law in drag.LAWS.items()]
    lines += ["  drag_porosity:"] + [f"    {name:<{width}} {meaning}" for name, meaning in drag.POROSITIES.items()]
    lines += ["  drag_correction:"]
    for name, c in drag.CORRECTIONS.items():
        lines.append(f"    {name:<{width}} {c.meaning}")
        lines += [f"      {p.name} [{p.unit}]: {p.meaning}, from {p.case_key}" for p in c.parameters]
    lines += ["  drag_model (older names):"]
    lines += [f"    {name:<14} = drag_law {law}, drag_porosity {porosity}" for name, (law, porosity) in drag.ALIASES.items()]
    return "\n".join(lines)
