"""Python peers of the coupling: in-house kernels on one side, the
established code on the other.

- :class:`ReferenceCfd` stands in for pcddFoam: each exchange it computes
  the PAF porosity of the particles with the reference kernels and returns
  a prescribed gas (uniform velocity and pressure gradient). A user's own
  gas solver plugs in the same way (override :meth:`gas_at`). It follows
  the schedule of its HELLO: on the overlapped one it also answers the first
  exchange with step 0 (a continued run: the step it continues from), as
  pcddFoam does (coupling/PROTOCOL.md).
- :func:`crosscheck` sits between the DEM side and pcddFoam: it forwards
  every frame both ways unchanged and writes, per exchange, how far
  pcddFoam's cell porosity is from the reference kernels' PAF for the same
  particles (``crosscheck.csv``).
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..models import kernels
from . import protocol as p


def _handshake(channel: p.Channel, mine: p.Hello, peer_name: str, who: str) -> None:
    """Send our HELLO, check the peer's; refuse (ERROR frame) on a mismatch."""
    channel.send(mine.frame())
    problem = p.mismatch(mine, p.Hello.from_frame(channel.receive(f"the {peer_name}'s HELLO")))
    if problem:
        channel.send_error(0, f"{who}: handshake refused: {problem}")
        raise p.ProtocolError("handshake refused: " + problem)


class ReferenceCfd:
    """The CFD side with the reference kernels and a prescribed gas."""

    def __init__(self, hello: p.Hello, gas_velocity=(0.0, 0.0, 0.0), pressure_gradient=(0.0, 0.0, 0.0),
                 eps_min: float = kernels.EPS_MIN, volume_ramp_steps: int = 50):
        self.hello = hello
        # fed and removed particles' volumes, as pcddFoam brings them in and out
        self.ramps = kernels.VolumeRamps(volume_ramp_steps)
        self._discs = None
        self.gas_velocity = np.asarray(gas_velocity, float)
        self.pressure_gradient = np.asarray(pressure_gradient, float)
        self.eps_min = eps_min
        x0, x1, y0, y1 = hello.domain[:4]
        self.x_edges = np.linspace(x0, x1, hello.grid[0] + 1)
        self.y_edges = np.linspace(y0, y1, hello.grid[1] + 1)

    def receive_particles(self, frame: p.Frame) -> None:
        """Once per exchange, before its answers: the particles of `frame`
        (fed and removed ones tracked by id)."""
        n = frame.count
        x = frame.array("x", 3, n)
        self._discs = self.ramps.update(frame.require("id", p.I64, 1, n).data, x[:, 0], x[:, 1],
                                        frame.array("radius", 1, n))

    def porosity(self, frame: p.Frame) -> tuple[np.ndarray, np.ndarray]:
        """(eps3d per cell in x-fastest order, eps of each particle's cell)."""
        n = frame.count
        x = frame.array("x", 3, n)
        if self._discs is None:
            self.receive_particles(frame)
        discs, weights = self._discs
        solid = kernels.paf_solid_fraction(discs[:, 0], discs[:, 1], discs[:, 2], self.x_edges, self.y_edges,
                                           weights)
        eps = kernels.eps3d_from_eps2d(1.0 - solid, self.eps_min)  # (nx, ny)
        nx, ny = self.hello.grid
        i = np.clip(np.searchsorted(self.x_edges, x[:, 0], side="right") - 1, 0, nx - 1)
        j = np.clip(np.searchsorted(self.y_edges, x[:, 1], side="right") - 1, 0, ny - 1)
        return eps.T.ravel(), eps[i, j]

    def gas_at(self, frame: p.Frame, step: int) -> tuple[np.ndarray, np.ndarray]:
        """Gas velocity and pressure gradient at the particles of `frame` after
        CFD step `step` (0: the initial gas); here prescribed."""
        n = frame.count
        return np.tile(self.gas_velocity, (n, 1)), np.tile(self.pressure_gradient, (n, 1))

    def answer(self, frame: p.Frame, step: int | None = None) -> p.Frame:
        step = frame.step if step is None else step
        eps_field, eps_cell = self.porosity(frame)
        u, gradp = self.gas_at(frame, step)
        return p.Frame(p.CFD_TO_DEM, step=step, time=frame.time, count=frame.count, fields=[
            p.Field.ints("id", frame.require("id", p.I64, 1, frame.count).data),
            p.Field.reals("u", u, 3), p.Field.reals("gradp", gradp, 3),
            p.Field.reals("eps_cell", eps_cell), p.Field.reals("eps_field", eps_field)])

    def serve(self, address: str, timeout: float = 120.0, start_step: int = 0) -> int:
        """Accept the DEM side, answer every exchange until END; returns the
        last exchange number. `start_step`: the exchanges a continued DEM run
        (from a restart file) has done already."""
        channel = p.Channel.accept(address, "DEM side", timeout)
        step = start_step
        try:
            _handshake(channel, self.hello, "DEM side", "reference CFD peer")
            while True:
                frame = channel.receive(f"DEM_TO_CFD of step {step + 1}")
                if frame.kind == p.END:
                    channel.send(p.Frame(p.END, step=step))
                    return step
                step += 1
                x0, x1, y0 = self.hello.domain[0], self.hello.domain[1], self.hello.domain[2]
                p.read_particles(frame, step, (x0, x1, y0))
                self.receive_particles(frame)
                if step == start_step + 1 and self.hello.schedule == "overlapped":
                    # the gas of the start (or of the step continued from) at these particles
                    channel.send(self.answer(frame, start_step))
                channel.send(self.answer(frame))
        except p.ProtocolError as e:
            channel.send_error(step, f"reference CFD peer: {e}")
            raise
        finally:
            channel.close()


def crosscheck(dem_address: str, cfd_address: str, hello: p.Hello, out_csv: Path,
               timeout: float = 120.0, volume_ramp_steps: int = 50) -> float:
    """Forward frames between the DEM side (which connects to ``dem_address``)
    and pcddFoam (listening on ``cfd_address``); write per exchange the largest
    difference between pcddFoam's cell porosity and the reference PAF. Returns
    the largest difference of the run. ``volume_ramp_steps``: pcddFoam's
    (the case's), so that fed and removed particles count as there."""
    reference = ReferenceCfd(hello, volume_ramp_steps=volume_ramp_steps)
    cfd = p.Channel.connect(cfd_address, "CFD side", timeout)
    dem = p.Channel.accept(dem_address, "DEM side", timeout)
    worst = 0.0
    with open(out_csv, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["step", "time", "particles", "max_abs_eps_difference", "max_abs_eps_cell_difference"])
        try:
            # Frames must pass through here: no shared memory between the two.
            cfd_hello = p.Hello.from_frame(cfd.receive("pcddFoam's HELLO"))
            dem.send(replace(cfd_hello, transport="stream").frame())
            dem_hello = p.Hello.from_frame(dem.receive("the DEM side's HELLO"))
            if dem_hello.schedule != "lockstep":
                message = "the cross-check pairs each DEM frame with pcddFoam's answer: it needs the lockstep schedule"
                dem.send_error(0, message)
                cfd.send_error(0, message)
                raise p.ProtocolError(message)
            cfd.send(replace(dem_hello, transport="stream").frame())
            while True:
                frame = dem.receive("the DEM side's next frame")
                cfd.send(frame)
                reply = cfd.receive("pcddFoam's answer")
                dem.send(reply)
                if frame.kind == p.END:
                    break
                reference.receive_particles(frame)
                eps_ref, cell_ref = reference.porosity(frame)
                diff = float(np.abs(reply.array("eps_field", 1) - eps_ref).max())
                cell = float(np.abs(reply.array("eps_cell", 1, frame.count) - cell_ref).max()) if frame.count else 0.0
                worst = max(worst, diff, cell)
                out.writerow([frame.step, repr(frame.time), frame.count, repr(diff), repr(cell)])
        finally:
            dem.close()
            cfd.close()
    return worst


class FixedBedDem:
    """The DEM side with particles that do not move (a fixed bed): it sends
    their state every exchange and collects the gas the CFD side returns.
    Stands in for LIGGGHTS against pcddFoam (or any CFD peer)."""

    def __init__(self, hello: p.Hello, x, y, radius, force=None):
        self.hello = hello
        n = len(x)
        self.ids = np.arange(1, n + 1)
        self.positions = np.column_stack([x, y, np.full(n, 0.5 * hello.domain[5])])
        self.radius = np.broadcast_to(np.asarray(radius, float), (n,)).copy()
        self.force = np.zeros((n, 3)) if force is None else np.asarray(force, float)
        self.replies: list[p.Frame] = []

    def frame(self, step: int) -> p.Frame:
        n = len(self.ids)
        return p.Frame(p.DEM_TO_CFD, step=step, time=(step - 1) * self.hello.cfd_dt, count=n, fields=[
            p.Field.ints("id", self.ids), p.Field.reals("x", self.positions, 3),
            p.Field.reals("v", np.zeros((n, 3)), 3), p.Field.reals("radius", self.radius),
            p.Field.reals("force", self.force, 3)])

    def run(self, address: str, exchanges: int, timeout: float = 120.0, start_step: int = 0) -> list[p.Frame]:
        """Every reply in step order; on the overlapped schedule these are
        steps 0 .. exchanges (the last one read after END is sent).
        `start_step`: the exchanges done before (a CFD side continued from a
        time folder)."""
        lag = 1 if self.hello.schedule == "overlapped" else 0
        channel = p.Channel.connect(address, "CFD side", timeout)
        try:
            _handshake(channel, self.hello, "CFD side", "fixed-bed DEM peer")
            for step in range(start_step + 1, exchanges + 1):
                channel.send(self.frame(step))
                reply = channel.receive(f"CFD_TO_DEM of step {step - lag}")
                p.read_gas(reply, step - lag, self.ids, self.hello.grid[0] * self.hello.grid[1])
                self.replies.append(reply)
            channel.send(p.Frame(p.END, step=exchanges))
            if lag:
                reply = channel.receive(f"CFD_TO_DEM of step {exchanges}")
                p.expect(reply, p.CFD_TO_DEM, exchanges, "CFD side")
                self.replies.append(reply)
            channel.receive("END")
        finally:
            channel.close()
        return self.replies
