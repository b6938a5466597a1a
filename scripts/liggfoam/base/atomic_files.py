"""Writing a run's result files so that a reader (ParaView, a batch, a
script polling the folder) never sees half of one: write beside, then
rename over."""

from __future__ import annotations

import csv
import os
from pathlib import Path


def _temporary(path: Path) -> Path:
    return path.with_name(path.name + ".tmp")


def write_text(path: Path, text: str) -> Path:
    path = Path(path)
    tmp = _temporary(path)
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def write_csv(path: Path, header: list[str], rows, float_format: str = ".10g") -> Path:
    """A CSV table; floats in `float_format`, None as an empty cell."""
    path = Path(path)
    tmp = _temporary(path)
    with open(tmp, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow([format(v, float_format) if isinstance(v, float) else ("" if v is None else v)
                             for v in row])
    os.replace(tmp, path)
    return path
