"""A run's progress on a terminal: a tqdm bar over the simulated time that
fits the terminal's width (and follows it when the window is resized),
with DEM steps per second, the wall time left as h:mm:ss, the particles and
the last solids flux. Elsewhere (a script, a batch, a log) the launcher
prints code_logs.progress_line every 10 s instead."""

from __future__ import annotations

import shutil
import sys

from tqdm import tqdm

from .code_logs import clock


class TerminalBar:
    def __init__(self, end_time: float, start_time: float = 0.0, stream=None):
        self.stream = stream or sys.stdout
        self.bar = tqdm(total=end_time, initial=start_time, file=self.stream, dynamic_ncols=True, leave=True,
                        bar_format="{l_bar}{bar}| t = {n:.4g}/{total:.4g} s{postfix}")

    def show(self, state: dict | None) -> None:
        """state: code_logs.progress_state's (None: the codes are starting)."""
        if state is None:
            self.bar.set_postfix_str("starting (handshake, set-up)", refresh=True)
            return
        self.bar.n = min(state["time"], self.bar.total)
        # the most that leaves the bar 20 columns of the terminal's width
        parts = [f"{state['rate']:.0f} DEM steps/s", f"ETA {clock(state['eta_s'])}", f"{state['particles']} particles",
                 state["flux"]]
        room = shutil.get_terminal_size((80, 24)).columns - len(f"100%|| t = {self.bar.n:.4g}/{self.bar.total:.4g} s") - 20
        while len(parts) > 2 and len(", ".join(parts)) + 2 > room:
            parts.pop()
        self.bar.set_postfix_str(", ".join(parts), refresh=False)
        self.bar.refresh()

    def say(self, *parts, **_) -> None:
        """A message above the bar (the launcher's echo while the bar shows)."""
        self.bar.write(" ".join(map(str, parts)).strip("\n"), file=self.stream)

    def close(self) -> None:
        self.bar.close()
