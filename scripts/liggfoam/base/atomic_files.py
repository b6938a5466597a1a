"""Writing a run's result files so that a reader (ParaView, a batch, a
script polling the folder) never sees half of one: write beside, then
rename over. The file beside has a name of its own for every writer, so
two writers of one file at once (the launcher's VTK conversion and a
``post`` on the running run) never write into each other's; the last
rename wins with a whole file. ``durable=True`` also flushes the file and
its folder to the disk before and after the rename, for what a restart
depends on (summary.json, a checkpoint's manifest): after a power cut it
is the old file or the new one, never an empty one."""

from __future__ import annotations

import contextlib
import csv
import os
import tempfile
from pathlib import Path


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _read_umask()  # once, at import: umask is the process's, not a thread's


def _sync_folder(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def replacing(path: Path, durable: bool = False):
    """Yields a temporary path in ``path``'s folder (hidden, ending in .tmp:
    no listing of the results' names takes it for one) and renames it over
    ``path`` when the block ends without an error; removes it otherwise."""
    path = Path(path)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        if durable:
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 is no result file's mode
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    if durable:
        _sync_folder(path.parent)


def write_text(path: Path, text: str, durable: bool = False) -> Path:
    path = Path(path)
    with replacing(path, durable) as tmp:
        tmp.write_text(text)
    return path


def write_csv(path: Path, header: list[str], rows, float_format: str = ".10g") -> Path:
    """A CSV table; floats in `float_format`, None as an empty cell."""
    path = Path(path)
    with replacing(path) as tmp, open(tmp, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow([format(v, float_format) if isinstance(v, float) else ("" if v is None else v)
                             for v in row])
    return path
