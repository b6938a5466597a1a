"""Protocol robustness: malformed frames, each fed to both
implementations as each end reads an exchange frame: the C++ end (the code
of fix couple/socket and pcddFoam, liggfoam/exchange_frames.h) under
AddressSanitizer and UBSan, and the Python end (liggfoam.coupling.protocol, the
readers of the Python peers). Every case must be rejected with a
ProtocolError: no other exception, no crash, no memory error, no hang.

The cases (deterministic, more than 200 per end and role) are structural:
truncations; every header word set wrong (magic, version, kind, step,
count, field count, reserved word, payload size); every field head set
wrong (name length, type, reserved byte, components, elements) and every
required field renamed; oversized lengths; out-of-order frames (the other
kind, HELLO, ERROR, a wrong step); NaN and Inf at random places of every
real field; wrong ids, unordered ids, bad radii and particles outside the
riser; random bytes; byte flips of the structural bytes. The C++ end also
gets shared-memory doorbells that lie (no region, the other half, a frame
larger than the half, a region holding another frame or a corrupted one).
"""

from __future__ import annotations

import socket
import struct
import subprocess
import threading

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.coupling import protocol as p

FUZZ = paths.ROOT / "build" / "tests" / "frame_fuzz"
STEP, N, CELLS = 3, 6, 4
HEADER = 48


def _particles(step=STEP, n=N) -> p.Frame:
    rng = np.random.default_rng(3)
    return p.Frame(p.DEM_TO_CFD, step=step, time=4e-6, count=n, fields=[
        p.Field.ints("id", np.arange(1, n + 1)), p.Field.reals("x", rng.uniform(1e-4, 9e-4, (n, 3)), 3),
        p.Field.reals("v", rng.normal(0, 0.1, (n, 3)), 3), p.Field.reals("radius", np.full(n, 2.7e-5)),
        p.Field.reals("force", rng.normal(0, 1e-9, (n, 3)), 3)])


def _gas(step=STEP, n=N) -> p.Frame:
    rng = np.random.default_rng(4)
    return p.Frame(p.CFD_TO_DEM, step=step, time=4e-6, count=n, fields=[
        p.Field.ints("id", np.arange(1, n + 1)), p.Field.reals("u", rng.normal(1.7, 0.1, (n, 3)), 3),
        p.Field.reals("gradp", rng.normal(0, 10, (n, 3)), 3), p.Field.reals("eps_cell", rng.uniform(0.5, 1, n)),
        p.Field.reals("eps_field", rng.uniform(0.5, 1, CELLS))])


def _field_heads(data: bytes) -> list[tuple[int, int, int, int]]:
    """(offset of the head, name length, offset of the data, data bytes) of every field."""
    out, at = [], HEADER
    nfields = struct.unpack_from("<I", data, 32)[0]
    for _ in range(nfields):
        name_len, type_, _r, ncomp, nelem = struct.unpack_from("<HBBIQ", data, at)
        data_at = at + 16 + (name_len + 7) // 8 * 8
        nbytes = nelem if type_ == p.TEXT else nelem * ncomp * 8
        out.append((at, name_len, data_at, nbytes))
        at = data_at + (nbytes + 7) // 8 * 8
    return out


def _put(data: bytes, offset: int, fmt: str, value) -> bytes:
    b = bytearray(data)
    struct.pack_into(fmt, b, offset, value)
    return bytes(b)


def _with_value(frame: p.Frame, name: str, index: int, value) -> bytes:
    f = p.decode(p.encode(frame))
    f.find(name).data[index] = value
    return p.encode(f)


def malformed(role: str) -> list[tuple[str, bytes]]:
    """Malformed streams for the end that reads `role`'s frame (dem: CFD_TO_DEM, cfd: DEM_TO_CFD)."""
    rng = np.random.default_rng(17 if role == "dem" else 29)
    good_frame = _gas() if role == "dem" else _particles()
    good = p.encode(good_frame)
    other = p.encode(_particles() if role == "dem" else _gas())
    cases: list[tuple[str, bytes]] = []
    add = lambda label, data: cases.append((label, data))  # noqa: E731

    for k, cut in enumerate(sorted(rng.choice(np.arange(1, len(good)), 40, replace=False))):
        add(f"truncated{k:02d}", good[:cut])
    add("empty", b"")
    for k, magic in enumerate((b"LGFN", b"\0\0\0\0", b"MFGL", b"lgfm")):
        add(f"magic{k}", magic + good[4:])
    for v in (0, 1, 3, 256, 65535):
        add(f"version{v}", _put(good, 4, "<H", v))
    for kind in (0, 6, 9, 65535):
        add(f"kind{kind}", _put(good, 6, "<H", kind))
    for kind in (p.HELLO, p.ERROR, p.END) if role == "dem" else (p.HELLO, p.ERROR, p.CFD_TO_DEM):
        add(f"wrong_kind{kind}", _put(good, 6, "<H", kind))
    add("other_kind_frame", other)
    for step in (STEP - 1, STEP + 1, 0, -5, 2**62):
        add(f"step{step}", _put(good, 8, "<q", step))
    for count in (-1, N - 1, N + 1, 10**12):
        add(f"count{count}", _put(good, 24, "<q", count))
    nf = len(good_frame.fields)
    for nfields in (0, nf - 1, nf + 1, 2**31, 2**32 - 1):
        add(f"nfields{nfields}", _put(good, 32, "<I", nfields))
    for flags in (1, 2, 3, 2**32 - 1):
        add(f"flags{flags}", _put(good, 36, "<I", flags))
    size = len(good) - HEADER
    for k, payload in enumerate((size - 8, size + 8, 0, 2**31, 2**40, 2**64 - 1)):
        add(f"payload{k}", _put(good, 40, "<Q", payload))
    for i, (head, name_len, data_at, nbytes) in enumerate(_field_heads(good)):
        for v in (0, 65, 200, name_len + 8):
            add(f"f{i}_namelen{v}", _put(good, head, "<H", v))
        for v in (0, 3, 4, 255, 1 if good[head + 2] == 2 else 2):
            add(f"f{i}_type{v}", _put(good, head + 2, "<B", v))
        for v in (1, 128):
            add(f"f{i}_reserved{v}", _put(good, head + 3, "<B", v))
        ncomp = struct.unpack_from("<I", good, head + 4)[0]
        for v in (0, 17, ncomp + 1, 2 if ncomp == 1 else 1):
            add(f"f{i}_ncomp{v}", _put(good, head + 4, "<I", v))
        nelem = struct.unpack_from("<Q", good, head + 8)[0]
        for v in (nelem + 1, max(nelem - 1, 0) if nelem else 7, 0 if nelem else 1, 2**60, 2**64 - 1):
            add(f"f{i}_nelem{v}", _put(good, head + 8, "<Q", v))
        b = bytearray(good)
        b[head + 16] ^= 0x20  # the name's first letter changes case: the field is missing
        add(f"f{i}_renamed", bytes(b))
    reals = [f.name for f in good_frame.fields if f.type == p.F64]
    for name in reals:
        size_of = good_frame.find(name).data.size
        for k, value in enumerate((np.nan, np.inf, -np.inf)):
            add(f"{name}_{k}", _with_value(good_frame, name, int(rng.integers(size_of)), value))
    if role == "dem":
        add("ids_changed", _with_value(good_frame, "id", 2, 99))
        add("ids_swapped", _with_value(_with_value_frame(good_frame, "id", 0, 2), "id", 1, 1))
    else:
        add("ids_unordered", _with_value(_with_value_frame(good_frame, "id", 0, 2), "id", 1, 1))
        add("ids_repeated", _with_value(good_frame, "id", 3, 3))
        add("radius_zero", _with_value(good_frame, "radius", 1, 0.0))
        add("radius_negative", _with_value(good_frame, "radius", 4, -2.7e-5))
        add("through_left_wall", _with_value(good_frame, "x", 3 * 2, -1e-5))
        add("through_right_wall", _with_value(good_frame, "x", 3 * 5, 2e-3))
        add("below_the_bottom", _with_value(good_frame, "x", 3 * 1 + 1, -1e-5))
    for k in range(20):
        add(f"random{k:02d}", rng.integers(0, 256, int(rng.integers(1, 400)), dtype=np.uint8).tobytes())
    # Byte flips of the structural bytes (not the time, not padding or data).
    structural = [i for i in range(HEADER) if not 16 <= i < 24]
    for head, name_len, _data_at, _nbytes in _field_heads(good):
        structural += [head + j for j in range(16)] + [head + 16 + j for j in range(name_len)]
    for k, at in enumerate(rng.choice(structural, 60, replace=False)):
        b = bytearray(good)
        b[at] ^= int(rng.integers(1, 256))
        add(f"flip{k:02d}_at{at}", bytes(b))
    return cases


def _with_value_frame(frame: p.Frame, name: str, index: int, value) -> p.Frame:
    return p.decode(_with_value(frame, name, index, value))


def shared_cases() -> list[tuple[str, bytes, bytes]]:
    """(label, region bytes, stream) for the C++ end reading CFD_TO_DEM from shared memory."""
    good = p.encode(_gas())
    bell = lambda frame, half=1: _put(frame[:HEADER], 36, "<I", half)  # noqa: E731
    cases = [("no_region_doorbell", b"", bell(good)),
             ("other_half", good, bell(good, 2)),
             ("doorbell_other_step", good, bell(_put(good, 8, "<q", STEP + 1))),
             ("doorbell_larger_than_half", good, _put(bell(good), 40, "<Q", 1 << 20)),
             ("region_empty", b"\0" * 64, bell(good))]
    for label, data in malformed("dem"):
        # (A region always holds the announced length: cutting it short only
        # leaves zeros, a frame of other values, so truncations stay out.)
        if len(data) >= HEADER and data[:4] == b"LGFM" and not label.startswith(("flags", "payload", "truncated")):
            try:
                p.decode_header(data[:HEADER])
            except p.ProtocolError:
                continue  # a header the doorbell itself would fail on: covered by the stream cases
            cases.append((f"region_{label}", data, bell(data)))
    return cases


def _write_cases(folder, role_cases: dict[str, list], shared: list) -> int:
    folder.mkdir(parents=True, exist_ok=True)
    count = 0
    for role, cases in role_cases.items():
        for k, (label, data) in enumerate(cases):
            (folder / f"{role}_{k:03d}_{label}.case").write_bytes(f"{role} {STEP} {N} {CELLS} 0\n".encode() + data)
            count += 1
    for k, (label, region, stream) in enumerate(shared):
        (folder / f"shm_{k:03d}_{label}.case").write_bytes(f"dem {STEP} {N} {CELLS} 1\n".encode()
                                                   + struct.pack("<Q", len(region)) + region + stream)
        count += 1
    return count


def test_the_valid_frames_are_accepted_by_both_ends(tmp_path):
    # The harness and the readers accept the unmutated frames: a rejection
    # below is the mutation's doing.
    assert p.read_particles(p.decode(p.encode(_particles())), STEP, (0.0, 1e-3, 0.0))["id"].tolist() == [1, 2, 3, 4, 5, 6]
    p.read_gas(p.decode(p.encode(_gas())), STEP, np.arange(1, N + 1), CELLS)
    folder = tmp_path / "valid"
    _write_cases(folder, {"cfd": [("good", p.encode(_particles()))], "dem": [("good", p.encode(_gas()))]},
                 [("good", p.encode(_gas()), _put(p.encode(_gas())[:HEADER], 36, "<I", 1))])
    result = subprocess.run([str(FUZZ), str(folder)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 1 and result.stdout.count("ACCEPTED") == 3, result.stdout + result.stderr


def test_cpp_end_rejects_every_malformed_frame_under_asan(tmp_path):
    assert FUZZ.is_file(), "run 'make build'"
    roles = {role: malformed(role) for role in ("dem", "cfd")}
    shared = shared_cases()
    assert all(len(cases) >= 200 for cases in roles.values()) and len(shared) >= 30
    total = _write_cases(tmp_path / "cases", roles, shared)
    result = subprocess.run([str(FUZZ), str(tmp_path / "cases")], capture_output=True, text=True, timeout=300)
    # ASan and UBSan report to stderr and exit non-zero on any memory error.
    assert result.returncode == 0, (result.stdout[-3000:] + result.stderr[-3000:])
    assert "ERROR: AddressSanitizer" not in result.stderr and "runtime error" not in result.stderr
    assert f"{total} cases, 0 accepted" in result.stdout
    assert result.stdout.count("rejected ") == total


def _python_receive(data: bytes, role: str) -> str:
    """Feed `data` to a Python Channel through a socket pair; the reader's message."""
    a, b = socket.socketpair()
    def send():
        try:
            a.sendall(data)
        except OSError:
            pass
        a.shutdown(socket.SHUT_WR)
    t = threading.Thread(target=send)
    t.start()
    channel = p.Channel(b, "fuzz sender", timeout=2.0)
    try:
        frame = channel.receive("the case's frame")
        if role == "cfd":
            p.read_particles(frame, STEP, (0.0, 1e-3, 0.0))
        else:
            p.read_gas(frame, STEP, np.arange(1, N + 1), CELLS)
        return ""
    except p.ProtocolError as e:
        return str(e)
    finally:
        t.join(5)
        channel.close()
        a.close()


@pytest.mark.parametrize("role", ["dem", "cfd"])
def test_python_end_rejects_every_malformed_frame(role):
    cases = malformed(role)
    assert len(cases) >= 200
    accepted = [label for label, data in cases if not _python_receive(data, role)]
    assert not accepted
