"""A private X display (Xvfb) for rendering without a screen.

An X server resets itself when its last client disconnects, and refuses
connections while it does. pvbatch connects more than once (it asks what
the display can do, closes, then opens its render window), so under
xvfb-run, whose server resets, the second connection fails now and then
("bad X server connection"): on a busy machine, one run in five. The
server here never resets (-noreset), chooses its own free display number
(-displayfd, claimed atomically, where xvfb-run guesses from lock files),
and is waited for until it has gone.
"""

from __future__ import annotations

import contextlib
import os
import select
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator

# The screen xvfb-run gives by default: true colour, large enough for a view.
SCREEN = "1280x1024x24"
START_TIMEOUT = 30.0  # [s] for the server to report its display number
STOP_TIMEOUT = 30.0   # [s] for it to exit once told to


@contextlib.contextmanager
def virtual_display() -> Iterator[str]:
    """A running Xvfb for the block; yields its DISPLAY (":N")."""
    server_program = shutil.which("Xvfb")
    if server_program is None:
        raise FileNotFoundError("Xvfb: not installed, and no display to render on (make deps installs it)")
    read_end, write_end = os.pipe()
    # A file, not a pipe, for the server's messages: nobody reads them while
    # it runs, and a full pipe would stall it.
    with tempfile.TemporaryFile() as messages:
        try:
            server = subprocess.Popen([server_program, "-displayfd", str(write_end), "-noreset", "-nolisten", "tcp",
                                       "-screen", "0", SCREEN],
                                      pass_fds=(write_end,), stdin=subprocess.DEVNULL,
                                      stdout=subprocess.DEVNULL, stderr=messages)
        finally:
            os.close(write_end)
        try:
            number = _read_display_number(read_end, server, messages)
            yield f":{number}"
        finally:
            os.close(read_end)
            _stop(server)


def _read_display_number(read_end: int, server: subprocess.Popen, messages) -> int:
    """The number Xvfb writes to the pipe once it accepts connections."""
    text = b""
    deadline = time.monotonic() + START_TIMEOUT
    while not text.endswith(b"\n"):
        left = deadline - time.monotonic()
        ready, _, _ = select.select([read_end], [], [], max(left, 0.0))
        if not ready:
            raise RuntimeError(f"Xvfb: no display number after {START_TIMEOUT:g} s")
        chunk = os.read(read_end, 64)
        if not chunk:  # the server exited before it was ready
            server.wait()
            messages.seek(0)
            message = " ".join(messages.read().decode(errors="replace").split()[-30:])
            raise RuntimeError(f"Xvfb exited (status {server.returncode}) before it was ready: {message}")
        text += chunk
    return int(text)


def _stop(server: subprocess.Popen) -> None:
    server.terminate()
    try:
        server.wait(timeout=STOP_TIMEOUT)
    except subprocess.TimeoutExpired:
        server.kill()
        server.wait()
