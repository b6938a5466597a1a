"""The wire protocol (coupling/PROTOCOL.md): the C++ and Python implementations
write byte-identical frames for the same content (the frames of
coupling/vectors/frames), reject the same bad frames and handshakes with the
same documented messages, and the Python channel keeps its timeouts."""

from __future__ import annotations

import re
import struct
import subprocess
import threading

import pytest

from liggfoam.base import paths
from liggfoam.coupling import protocol as p
from liggfoam.coupling.vectors import VECTORS_DIR

FRAMES = sorted((VECTORS_DIR / "frames").glob("*.bin"))
CHECK = paths.ROOT / "build" / "tests" / "frame_check"


def cpp(*args, input_bytes=None):
    assert CHECK.is_file(), "run 'make build'"
    return subprocess.run([str(CHECK), *map(str, args)], capture_output=True, input=input_bytes)


def test_all_kinds_have_vectors():
    assert {f.stem for f in FRAMES} == {"hello_dem", "hello_cfd", "dem_to_cfd", "cfd_to_dem", "end", "error"}


@pytest.mark.parametrize("path", FRAMES, ids=[f.stem for f in FRAMES])
def test_cpp_and_python_write_identical_bytes(path):
    original = path.read_bytes()
    assert p.encode(p.decode(original)) == original
    result = cpp("recode", path)
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout == original


@pytest.mark.parametrize("name", ["dem_to_cfd", "cfd_to_dem", "end"])
def test_frames_laid_out_in_place_are_the_encoded_bytes(name):
    # FrameBuilder (the exchange frames written straight into shared memory
    # or the send buffer) gives the bytes of encode() for the same content.
    original = (VECTORS_DIR / "frames" / f"{name}.bin").read_bytes()
    result = cpp("build", VECTORS_DIR / "frames" / f"{name}.bin")
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout == original


def _variant(tmp_path, name, data):
    out = tmp_path / name
    out.write_bytes(data)
    return out


@pytest.mark.parametrize("change, message", [
    (lambda b: b[:4] + struct.pack("<H", 1) + b[6:], "protocol version 1 (or another byte order)"),
    (lambda b: b[:36] + struct.pack("<I", 1) + b[40:], "a shared-memory doorbell where a whole frame was expected"),
    (lambda b: b[:36] + struct.pack("<I", 7) + b[40:], "reserved header word 7 (0, 1 or 2 allowed)"),
    (lambda b: b"XXXX" + b[4:], "bad magic"),
    (lambda b: b[:6] + struct.pack("<H", 9) + b[8:], "unknown frame kind 9"),
    (lambda b: b[:40] + struct.pack("<Q", len(b) - 48 + 8) + b[48:], "frame length does not match"),
    (lambda b: b[:40] + struct.pack("<Q", 1 << 31) + b[48:], "above the 1 GiB limit"),
    (lambda b: b[:48 + 2] + bytes([7]) + b[48 + 3:], "unknown field type 7"),
    (lambda b: b[:48 + 3] + bytes([9]) + b[48 + 4:], "field reserved byte 9 (must be 0)"),
    (lambda b: b[:32] + struct.pack("<I", 1 << 30) + b[36:], "frame announces 1073741824 fields in"),
    (lambda b: b[:-16], "frame length does not match"),
])
def test_both_reject_bad_frames_with_the_same_message(tmp_path, change, message):
    bad = _variant(tmp_path, "bad.bin", change((VECTORS_DIR / "frames" / "dem_to_cfd.bin").read_bytes()))
    with pytest.raises(p.ProtocolError, match=re.escape(message)):
        p.decode(bad.read_bytes())
    result = cpp("recode", bad)
    assert result.returncode == 1 and message in result.stderr.decode()


def _hello(**change) -> p.Hello:
    base = p.Hello.from_frame(p.decode((VECTORS_DIR / "frames" / "hello_cfd.bin").read_bytes()))
    return p.Hello(**{**base.__dict__, **change})


@pytest.mark.parametrize("change, message", [
    ({}, ""),
    ({"cfd_dt": 2.5e-6, "interval": 10}, "CFD step 2.5000000000000002e-06 s vs 1.9999999999999999e-06 s"),
    ({"dem_dt": 2e-7}, "DEM step 1.9999999999999999e-07 s vs 2.4999999999999999e-07 s"),
    ({"grid": [10, 161]}, "grid 10 x 161 vs 10 x 160"),
    ({"domain": [0.0, 2.5e-3, 0.0, 41e-3, 0.0, 54e-6]}, "domain bound 3"),
    ({"capacity": 10}, "DEM capacity 10000 particles above the CFD's 10"),
    ({"side": "dem"}, "peer side 'dem', expected 'cfd'"),
])
def test_handshake_checks_agree(tmp_path, change, message):
    mine = p.Hello.from_frame(p.decode((VECTORS_DIR / "frames" / "hello_dem.bin").read_bytes()))
    theirs = _hello(**change)
    py = p.mismatch(mine, theirs)
    assert (message in py) if message else py == ""
    a = _variant(tmp_path, "mine.bin", p.encode(mine.frame()))
    b = _variant(tmp_path, "theirs.bin", p.encode(theirs.frame()))
    result = cpp("hello", a, b)
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout.decode().strip() == py


def test_channel_round_trip_and_timeouts(tmp_path):
    address = f"unix:{tmp_path}/s.sock"
    frame = p.decode((VECTORS_DIR / "frames" / "cfd_to_dem.bin").read_bytes())
    got = {}

    def server():
        ch = p.Channel.accept(address, "DEM side", timeout=10)
        got["frame"] = ch.receive("a frame")
        ch.send(p.Frame(p.END, step=1))
        got["error"] = None
        try:
            ch.receive("nothing")  # the client closes: a clear error, no hang
        except p.ProtocolError as e:
            got["error"] = str(e)
        ch.close()

    t = threading.Thread(target=server)
    t.start()
    client = p.Channel.connect(address, "CFD side", timeout=10)
    client.send(frame)
    assert client.receive("END").kind == p.END
    client.close()
    t.join(10)
    assert p.encode(got["frame"]) == p.encode(frame)
    assert "closed the connection" in got["error"]

    with pytest.raises(p.ProtocolError, match="cannot connect to the CFD side"):
        p.Channel.connect(f"unix:{tmp_path}/nobody.sock", "CFD side", timeout=0.3)
    with pytest.raises(p.ProtocolError, match="no DEM side connected"):
        p.Channel.accept(f"unix:{tmp_path}/lonely.sock", "DEM side", timeout=0.3)


def test_silent_peer_times_out(tmp_path):
    address = f"unix:{tmp_path}/t.sock"
    done = threading.Event()

    def silent_server():
        ch = p.Channel.accept(address, "DEM side", timeout=5)
        done.wait(5)
        ch.close()

    t = threading.Thread(target=silent_server)
    t.start()
    client = p.Channel.connect(address, "CFD side", timeout=0.5)
    with pytest.raises(p.ProtocolError, match="sent nothing for 0.5 s while waiting for HELLO"):
        client.receive("HELLO")
    done.set()
    t.join(5)
