"""The liggfoam wire protocol, version 2, in Python (coupling/PROTOCOL.md).

Byte-identical to the C++ implementation (coupling/include/liggfoam/protocol.h)
for the same content. A :class:`Channel` is one end of a connection with a
timeout on every wait; :class:`Hello` is the handshake and
:func:`mismatch` its check. Peers built on these (``liggfoam.coupling.peers``) can
stand in for either code.
"""

from __future__ import annotations

import socket
import struct
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

VERSION = 2
MAGIC = b"LGFM"
HEADER = struct.Struct("<4sHHqdqIIQ")  # 48 bytes
FIELD = struct.Struct("<HBBIQ")       # 16 bytes
MAX_PAYLOAD = 1 << 30

HELLO, DEM_TO_CFD, CFD_TO_DEM, END, ERROR = 1, 2, 3, 4, 5
KIND_NAMES = {HELLO: "HELLO", DEM_TO_CFD: "DEM_TO_CFD", CFD_TO_DEM: "CFD_TO_DEM", END: "END", ERROR: "ERROR"}
F64, I64, TEXT = 1, 2, 3
DEM_SENDS = "id,x,v,radius,force"
CFD_SENDS = "id,u,gradp,eps_cell,eps_field"
SCHEDULES = ("lockstep", "overlapped")  # PROTOCOL.md, Schedules


class ProtocolError(RuntimeError):
    """A frame or a peer that does not follow the protocol; the message says how."""


@dataclass
class Field:
    name: str
    type: int
    ncomp: int
    data: object  # np.ndarray (float64 / int64, shape (n*ncomp,)) or str

    @staticmethod
    def reals(name: str, values, ncomp: int = 1) -> "Field":
        return Field(name, F64, ncomp, np.ascontiguousarray(values, dtype="<f8").ravel())

    @staticmethod
    def ints(name: str, values, ncomp: int = 1) -> "Field":
        return Field(name, I64, ncomp, np.ascontiguousarray(values, dtype="<i8").ravel())

    @staticmethod
    def text(name: str, value: str) -> "Field":
        return Field(name, TEXT, 1, value)

    @property
    def nelem(self) -> int:
        if self.type == TEXT:
            return len(self.data.encode())
        return self.data.size // self.ncomp


@dataclass
class Frame:
    kind: int
    step: int = 0
    time: float = 0.0
    count: int = 0
    fields: list[Field] = field(default_factory=list)

    def find(self, name: str) -> Field | None:
        return next((f for f in self.fields if f.name == name), None)

    def require(self, name: str, type_: int, ncomp: int, nelem: int | None = None) -> Field:
        f = self.find(name)
        kind = KIND_NAMES.get(self.kind, str(self.kind))
        if f is None:
            raise ProtocolError(f"{kind} frame lacks field '{name}'")
        if f.type != type_ or f.ncomp != ncomp or (nelem is not None and f.nelem != nelem):
            raise ProtocolError(f"{kind} field '{name}' has type {f.type} x {f.ncomp}, {f.nelem} elements; "
                                f"expected type {type_} x {ncomp}, {nelem} elements")
        return f

    def array(self, name: str, ncomp: int, nelem: int | None = None) -> np.ndarray:
        f = self.require(name, F64, ncomp, nelem)
        return f.data.reshape(-1, ncomp) if ncomp > 1 else f.data


def _pad(n: int) -> int:
    return (n + 7) // 8 * 8


def encode(frame: Frame) -> bytes:
    parts = []
    for f in frame.fields:
        name = f.name.encode("ascii")
        if not 1 <= len(name) <= 64:
            raise ProtocolError(f"field name {f.name!r} must be 1-64 bytes")
        data = f.data.encode() if f.type == TEXT else f.data.astype("<f8" if f.type == F64 else "<i8").tobytes()
        parts.append(FIELD.pack(len(name), f.type, 0, f.ncomp, f.nelem))
        parts.append(name + b"\0" * (_pad(len(name)) - len(name)))
        parts.append(data + b"\0" * (_pad(len(data)) - len(data)))
    payload = b"".join(parts)
    return HEADER.pack(MAGIC, VERSION, frame.kind, frame.step, frame.time, frame.count,
                       len(frame.fields), 0, len(payload)) + payload


def decode_header(header: bytes) -> tuple[Frame, int, int]:
    if len(header) != HEADER.size:
        raise ProtocolError("frame shorter than its header")
    magic, version, kind, step, t, count, nfields, flags, size = HEADER.unpack(header)
    if magic != MAGIC:
        raise ProtocolError("not a liggfoam frame (bad magic)")
    if version != VERSION:
        raise ProtocolError(f"protocol version {version} (or another byte order); this side speaks {VERSION}")
    if kind not in KIND_NAMES:
        raise ProtocolError(f"unknown frame kind {kind}")
    if flags > 2:
        raise ProtocolError(f"reserved header word {flags} (0, 1 or 2 allowed)")
    if size > MAX_PAYLOAD:
        raise ProtocolError(f"payload of {size} bytes is above the 1 GiB limit")
    if count < 0:
        raise ProtocolError("negative particle count")
    if flags:  # this implementation never shares memory
        raise ProtocolError("a shared-memory doorbell where a whole frame was expected")
    return Frame(kind, step, t, count), nfields, size


def decode_payload(frame: Frame, nfields: int, payload: bytes) -> Frame:
    at, size = 0, len(payload)

    def need(n, what):
        if n > size - at:
            raise ProtocolError(f"frame ends inside {what}")

    if nfields > size // 16:
        raise ProtocolError(f"frame announces {nfields} fields in {size} bytes")
    for _ in range(nfields):
        need(FIELD.size, "a field header")
        name_len, type_, reserved, ncomp, nelem = FIELD.unpack_from(payload, at)
        at += FIELD.size
        if not 1 <= name_len <= 64:
            raise ProtocolError(f"field name length {name_len}")
        if type_ not in (F64, I64, TEXT):
            raise ProtocolError(f"unknown field type {type_}")
        if reserved:
            raise ProtocolError(f"field reserved byte {reserved} (must be 0)")
        if not 1 <= ncomp <= 16:
            raise ProtocolError(f"field with {ncomp} components")
        need(_pad(name_len), "a field name")
        name = payload[at:at + name_len].decode("ascii", errors="replace")
        at += _pad(name_len)
        if nelem > MAX_PAYLOAD:
            raise ProtocolError(f"field '{name}' is too large")
        nbytes = nelem if type_ == TEXT else nelem * ncomp * 8
        need(_pad(nbytes), "field data")
        raw = payload[at:at + nbytes]
        if type_ == TEXT:
            data = raw.decode("utf-8", errors="replace")
        else:
            data = np.frombuffer(raw, dtype="<f8" if type_ == F64 else "<i8").copy()
        at += _pad(nbytes)
        frame.fields.append(Field(name, type_, ncomp, data))
    if at != size:
        raise ProtocolError(f"payload size {size} does not match its fields ({at} bytes)")
    return frame


def decode(data: bytes) -> Frame:
    frame, nfields, size = decode_header(data[:HEADER.size])
    if len(data) - HEADER.size != size:
        raise ProtocolError("frame length does not match its payload size")
    return decode_payload(frame, nfields, data[HEADER.size:])


# --- handshake ------------------------------------------------------------------

@dataclass
class Hello:
    side: str
    dem_dt: float
    cfd_dt: float
    interval: int
    domain: Sequence[float]
    grid: Sequence[int]
    capacity: int
    sends: str
    units: str = "SI"
    schedule: str = "lockstep"
    transport: str = "stream"  # this implementation never shares memory (PROTOCOL.md)

    def frame(self) -> Frame:
        return Frame(HELLO, fields=[
            Field.text("side", self.side), Field.text("units", self.units),
            Field.reals("dem_dt", [self.dem_dt]), Field.reals("cfd_dt", [self.cfd_dt]),
            Field.ints("interval", [self.interval]), Field.reals("domain", list(self.domain)),
            Field.ints("grid", list(self.grid)), Field.ints("capacity", [self.capacity]),
            Field.text("sends", self.sends), Field.text("schedule", self.schedule),
            Field.text("transport", self.transport)])

    @staticmethod
    def from_frame(f: Frame) -> "Hello":
        if f.kind != HELLO:
            raise ProtocolError(f"expected HELLO, got {KIND_NAMES[f.kind]}")
        text = {n: f.require(n, TEXT, 1).data for n in ("side", "units", "sends", "schedule", "transport")}
        return Hello(side=text["side"], units=text["units"], sends=text["sends"], schedule=text["schedule"],
                     transport=text["transport"],
                     dem_dt=float(f.require("dem_dt", F64, 1, 1).data[0]),
                     cfd_dt=float(f.require("cfd_dt", F64, 1, 1).data[0]),
                     interval=int(f.require("interval", I64, 1, 1).data[0]),
                     domain=f.require("domain", F64, 1, 6).data.tolist(),
                     grid=f.require("grid", I64, 1, 2).data.tolist(),
                     capacity=int(f.require("capacity", I64, 1, 1).data[0]))


def _num(v: float) -> str:
    return "%.17g" % v


def mismatch(mine: Hello, theirs: Hello) -> str:
    """'' if the handshakes agree, else what differs (the C++ rule and wording)."""
    def close(a, b):
        return abs(a - b) <= 1e-12 * max(abs(a), abs(b))
    want_side = "cfd" if mine.side == "dem" else "dem"
    if theirs.side != want_side:
        return f"peer side '{theirs.side}', expected '{want_side}'"
    if theirs.units != mine.units:
        return f"units '{theirs.units}' vs '{mine.units}'"
    if not close(theirs.dem_dt, mine.dem_dt):
        return f"DEM step {_num(theirs.dem_dt)} s vs {_num(mine.dem_dt)} s"
    if not close(theirs.cfd_dt, mine.cfd_dt):
        return f"CFD step {_num(theirs.cfd_dt)} s vs {_num(mine.cfd_dt)} s"
    ratio = mine.cfd_dt / mine.dem_dt
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) != mine.interval:
        return f"exchange interval {mine.interval} is not CFD step / DEM step = {_num(ratio)}"
    if theirs.interval != mine.interval:
        return f"exchange interval {theirs.interval} vs {mine.interval}"
    if theirs.schedule != mine.schedule:
        return f"coupling schedule '{theirs.schedule}' vs '{mine.schedule}'"
    for k in range(6):
        if not close(theirs.domain[k], mine.domain[k]):
            return f"domain bound {k}: {_num(theirs.domain[k])} vs {_num(mine.domain[k])}"
    if list(theirs.grid) != list(mine.grid):
        return f"grid {theirs.grid[0]} x {theirs.grid[1]} vs {mine.grid[0]} x {mine.grid[1]}"
    dem_cap, cfd_cap = ((mine.capacity, theirs.capacity) if mine.side == "dem"
                        else (theirs.capacity, mine.capacity))
    if dem_cap > cfd_cap:
        return f"DEM capacity {dem_cap} particles above the CFD's {cfd_cap}"
    if theirs.transport not in ("stream", "shm"):
        return f"transport '{theirs.transport}', expected 'stream' or 'shm'"
    want_sends = DEM_SENDS if theirs.side == "dem" else CFD_SENDS
    if theirs.sends != want_sends:
        return f"peer sends '{theirs.sends}', expected '{want_sends}'"
    return ""


# --- transport --------------------------------------------------------------------

def parse_address(text: str) -> tuple[int, object]:
    """('unix:PATH' | 'tcp:HOST:PORT') -> (family, socket address)."""
    if text.startswith("unix:"):
        path = text[5:]
        if not path or len(path.encode()) >= 108:
            raise ProtocolError(f"unix socket path '{path}' is empty or too long")
        return socket.AF_UNIX, path
    if text.startswith("tcp:"):
        host, sep, port = text[4:].rpartition(":")
        if not sep or not port.isdigit() or not 1 <= int(port) <= 65535:
            raise ProtocolError(f"tcp address '{text}' needs tcp:HOST:PORT with a port 1-65535")
        return socket.AF_INET, (host or "127.0.0.1", int(port))
    raise ProtocolError(f"address '{text}' must start with unix: or tcp:")


class Channel:
    """One end of a connection; every wait has ``timeout`` seconds."""

    def __init__(self, sock: socket.socket, peer: str, timeout: float):
        self.sock, self.peer, self.timeout = sock, peer, timeout
        sock.settimeout(timeout)
        for option in (socket.SO_SNDBUF, socket.SO_RCVBUF):  # a whole exchange frame (as the C++ end)
            try:
                sock.setsockopt(socket.SOL_SOCKET, option, 4 << 20)
            except OSError:
                pass

    @classmethod
    def accept(cls, address: str, peer: str, timeout: float) -> "Channel":
        family, addr = parse_address(address)
        server = socket.socket(family, socket.SOCK_STREAM)
        try:
            if family == socket.AF_UNIX:
                import os
                if os.path.exists(addr):
                    os.unlink(addr)
            else:
                server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            server.bind(addr)
            server.listen(1)
            server.settimeout(timeout)
            try:
                conn, _ = server.accept()
            except socket.timeout:
                raise ProtocolError(f"no {peer} connected to {address} within {_num(timeout)} s") from None
        finally:
            server.close()
            if family == socket.AF_UNIX:
                import os
                if os.path.exists(addr):
                    os.unlink(addr)
        return cls(conn, peer, timeout)

    @classmethod
    def connect(cls, address: str, peer: str, timeout: float) -> "Channel":
        family, addr = parse_address(address)
        deadline = time.monotonic() + timeout
        while True:
            sock = socket.socket(family, socket.SOCK_STREAM)
            try:
                sock.connect(addr)
                if family == socket.AF_INET:
                    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                return cls(sock, peer, timeout)
            except OSError:
                sock.close()
                if time.monotonic() > deadline:
                    raise ProtocolError(f"cannot connect to the {peer} at {address} within {_num(timeout)} s") from None
                time.sleep(0.05)

    def send(self, frame: Frame) -> None:
        try:
            self.sock.sendall(encode(frame))
        except OSError as e:
            raise ProtocolError(f"sending {KIND_NAMES[frame.kind]} to the {self.peer} failed: {e}") from None

    def _read(self, n: int, waiting_for: str) -> bytes:
        chunks, got = [], 0
        while got < n:
            try:
                chunk = self.sock.recv(min(n - got, 1 << 20))
            except socket.timeout:
                raise ProtocolError(f"the {self.peer} sent nothing for {_num(self.timeout)} s while waiting "
                                    f"for {waiting_for}") from None
            if not chunk:
                raise ProtocolError(f"the {self.peer} closed the connection while this side waited for {waiting_for}")
            chunks.append(chunk)
            got += len(chunk)
        return b"".join(chunks)

    def receive(self, waiting_for: str) -> Frame:
        try:
            frame, nfields, size = decode_header(self._read(HEADER.size, waiting_for))
            frame = decode_payload(frame, nfields, self._read(size, waiting_for))
        except ProtocolError as e:
            if str(e).startswith("the "):
                raise
            raise ProtocolError(f"malformed frame from the {self.peer} ({waiting_for}): {e}") from None
        if frame.kind == ERROR:
            message = frame.find("message")
            raise ProtocolError(f"the {self.peer} reported at step {frame.step}: "
                                f"{message.data if message else '(no message)'}")
        return frame

    def send_error(self, step: int, message: str) -> None:
        try:
            self.send(Frame(ERROR, step=step, fields=[Field.text("message", message)]))
        except ProtocolError:
            pass

    def close(self) -> None:
        self.sock.close()


def expect(frame: Frame, kind: int, step: int, peer: str) -> None:
    if frame.kind != kind:
        raise ProtocolError(f"expected {KIND_NAMES[kind]} for step {step} from the {peer}, got {KIND_NAMES[frame.kind]}")
    if frame.step != step:
        raise ProtocolError(f"the {peer} sent step {frame.step}, expected step {step}")


# --- what each end requires of an exchange frame (as liggfoam/exchange_frames.h) ---

def _require_finite(what: str, name: str, values: np.ndarray, ids, label: str = "particle") -> None:
    bad = np.flatnonzero(~np.isfinite(values.ravel()))
    if bad.size:
        k = int(bad[0])
        ncomp = values.shape[1] if values.ndim > 1 else 1
        element = k // ncomp
        where = f"{label} {int(ids[element]) if ids is not None else element}"
        if ncomp > 1:
            where += f" (component {k % ncomp})"
        raise ProtocolError(f"{what}: {name} of {where} is {_num(float(values.ravel()[k]))}")


def read_particles(frame: Frame, step: int, bounds=(-np.inf, np.inf, -np.inf), max_cfl: float = np.inf,
                   dem_dt: float = 0.0) -> dict[str, np.ndarray]:
    """DEM_TO_CFD as a CFD side reads it: id, x, v, radius, force, each checked
    (ids increasing, values finite, radii positive, particles inside the
    riser's walls and bottom ``bounds`` = (x0, x1, y0), |v| dem_dt / d_p at
    most ``max_cfl``)."""
    expect(frame, DEM_TO_CFD, step, "DEM side")
    n = frame.count
    out = {"id": frame.require("id", I64, 1, n).data, "x": frame.array("x", 3, n), "v": frame.array("v", 3, n),
           "radius": frame.array("radius", 1, n), "force": frame.array("force", 3, n)}
    what = f"DEM_TO_CFD of step {step}"
    ids = out["id"]
    down = np.flatnonzero(np.diff(ids) <= 0)
    if down.size:
        k = int(down[0]) + 1
        raise ProtocolError(f"{what}: ids not increasing ({int(ids[k - 1])} then {int(ids[k])})")
    for key, name in (("x", "position"), ("v", "velocity"), ("radius", "radius"), ("force", "force")):
        _require_finite(what, name, out[key], ids)
    bad = np.flatnonzero(~(out["radius"] > 0))
    if bad.size:
        raise ProtocolError(f"{what}: radius of particle {int(ids[bad[0]])} is {_num(float(out['radius'][bad[0]]))}")
    x0, x1, y0 = bounds
    x, y = out["x"][:, 0], out["x"][:, 1]
    outside = np.flatnonzero((x < x0) | (x > x1) | (y < y0))
    if outside.size:
        k = int(outside[0])
        raise ProtocolError(f"{what}: particle {int(ids[k])} at x = {_num(float(x[k]))} m, y = {_num(float(y[k]))} m "
                            f"left the riser (walls x = {_num(x0)}, {_num(x1)} m, bottom y = {_num(y0)} m) "
                            "other than through the outlet")
    speed = np.linalg.norm(out["v"], axis=1)
    cfl = speed * dem_dt / (2 * out["radius"])
    fast = np.flatnonzero(cfl > max_cfl)
    if fast.size:
        k = int(fast[0])
        raise ProtocolError(f"{what}: particle {int(ids[k])} moves {float(cfl[k]):.6g} of its diameter per DEM "
                            f"step (|v| = {float(speed[k]):.6g} m/s), above max_particle_cfl {max_cfl:.6g}")
    return out


def read_gas(frame: Frame, step: int, asked: np.ndarray, cells: int) -> dict[str, np.ndarray]:
    """CFD_TO_DEM as a DEM side reads it: the answer for the particles
    ``asked`` (the ids sent with that step) on ``cells`` cells, checked."""
    expect(frame, CFD_TO_DEM, step, "CFD side")
    n = len(asked)
    if frame.count != n:
        raise ProtocolError(f"the CFD side answered step {step} for {frame.count} particles, {n} were sent")
    ids = frame.require("id", I64, 1, n).data
    if not np.array_equal(ids, asked):
        raise ProtocolError(f"the CFD side's ids differ from those sent with step {step}")
    out = {"u": frame.array("u", 3, n), "gradp": frame.array("gradp", 3, n),
           "eps_cell": frame.array("eps_cell", 1, n), "eps_field": frame.array("eps_field", 1, cells)}
    what = f"CFD_TO_DEM of step {step}"
    for key, name in (("u", "gas velocity"), ("gradp", "pressure gradient"), ("eps_cell", "cell porosity")):
        _require_finite(what, name, out[key], ids)
    _require_finite(what, "porosity", out["eps_field"], None, "cell")
    return out
