"""Coupled runs: liggghts-pcdd and pcddFoam (or a Python peer) over a socket.

Independent values: particle conservation with the feed (count law), the
momentum exchanged (the gas gets minus the particles' drag, 1e-10), the
physics limits (no gas: the bed settles; fast gas: it is carried out), the
reference kernels' PAF (cross-check, 1e-12), and the failure rules."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

from liggfoam.base import paths
from liggfoam.runs import run_outputs, series_file
from liggfoam.coupling import protocol as p
from liggfoam.inputs.case import load_case
from liggfoam.base.foam_io import read_gas_steps, read_log_records
from liggfoam.runs.launch import run
from liggfoam.runs.run_folder import prepare_run
from liggfoam.base.mpi import mpi_env, mpirun_command
from liggfoam.coupling.peers import FixedBedDem, ReferenceCfd, crosscheck

from conftest import processes_of, thermo_rows

SMOKE = paths.CASES / "smoke"


def _quiet(*_args, **_kw):
    pass


def _dump_rows(run_dir):
    """Particle rows (id x y vx vy radius eps ...) of every snapshot of a run, by id."""
    snaps = {}
    # the series file's (a launched run) and every text one (a DEM against a test peer: no summary)
    for step, path in series_file.stored_snapshots(run_dir) + run_outputs.snapshot_files(run_dir):
        parts = run_outputs.read_particles(path, 1.0)
        snaps[step] = np.column_stack([parts[c] for c in run_outputs.PARTICLE_COLUMNS])
    return snaps


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "run"
    started = time.monotonic()
    summary = run(load_case(SMOKE), out, echo=_quiet)
    summary["_seconds"] = time.monotonic() - started
    return out, summary


def test_smoke_run_completes_and_conserves(smoke_run):
    out, summary = smoke_run
    assert summary["status"] == "complete", summary.get("messages")
    assert summary["exit_status"] == {"dem": 0, "cfd": 0}
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"
    assert summary["_seconds"] < 60
    table = run_outputs.thermo_table((out / "dem" / "log.liggghts").read_text())
    assert len(table["step"]) == 8000 // 400 + 1
    # refill: particles in the riser stay 200 (removed = fed), fed at the
    # lowest free places (the bottom rows of the riser, not higher)
    assert (table["particles"] == 200).all() and (table["removed"] == table["fed"]).all()
    assert table["feed_top"].max() < 0.25 * 4e-3
    # virtual particles: images of those within 3h = 405 um of a side wall
    # of the 1 mm riser, at most one each (no particle is within 3h of both)
    assert (table["virtual"] > 0).all() and (table["virtual"] <= 200).all()
    final = summary["final"]
    assert final["exchanges"] == 1000
    # Where the time went: the toolkit's fixes and pcddFoam's phases, each
    # within the loop it is part of.
    phases, timings = summary["timings_s"]["phases"], summary["timings_s"]
    assert {"pcdd/drag neighbourhood", "pcdd/drag drag", "riser/feed outlet and feed", "wall/vdw force"} <= set(phases["dem"])
    own = {k: v for k, v in phases["dem"].items() if not k.startswith("liggghts ")}
    stock = {k: v for k, v in phases["dem"].items() if k.startswith("liggghts ")}
    # LIGGGHTS's breakdown adds up to its loop (its rounding: 1e-3); the
    # toolkit's fixes are part of its "other".
    assert abs(sum(stock.values()) - timings["dem_loop"]) <= 1e-3 * timings["dem_loop"]
    assert 0 < sum(own.values()) < stock["liggghts other (integration and all fixes)"]
    assert set(phases["cfd"]) == {"receive", "particles", "gas solve", "writing", "gas at the particles", "send"}
    assert 0 < sum(phases["cfd"].values()) < timings["wall"]
    # Fast gas (3 m/s): carried up and out.
    assert final["mean_vy"] > 0.3 and final["removed"] > 10


def test_smoke_run_momentum_exchange(smoke_run):
    """The gas's log holds a step's whole block on the first step and at
    each gas write (every 250 of the 1000 steps: gas_log_every 0), its
    table of gas steps a row for every step; the momentum each whole
    step exchanged balances, and every step's gas volume."""
    out, _ = smoke_run
    log = (out / "cfd" / "log.pcddFoam").read_text()
    shown = [float(line.split()[2]) for line in log.splitlines() if line.startswith("Time = ")]
    np.testing.assert_allclose(shown, np.array([1, 250, 500, 750, 1000]) * 2e-6, rtol=1e-9)
    records = [line for line in log.splitlines() if line.startswith("momentumExchange:")]
    assert len(records) == 5
    vec = re.compile(r"onParticles = \((\S+) (\S+) (\S+)\) onGas = \((\S+) (\S+) (\S+)\)")
    for line in records:
        fp = np.array(vec.search(line).groups()[:3], dtype=float)
        fg = np.array(vec.search(line).groups()[3:], dtype=float)
        assert np.abs(fp + fg).max() <= 1e-10 * np.abs(fp).max(), line
    steps = read_gas_steps(out / "cfd")
    np.testing.assert_allclose(steps["time"], np.arange(1, 1001) * 2e-6, rtol=1e-9)
    inflow = 3.0 * 1e-3 * 54e-6
    assert np.abs(steps["imbalance"]).max() < 1e-8 * inflow
    np.testing.assert_allclose(steps["inlet"], inflow, rtol=1e-9)
    # the table's values are the log's, at the steps the log shows
    logged = read_log_records(out / "cfd" / "log.pcddFoam", "massBalance")
    at = np.searchsorted(steps["time"], np.array(shown) * (1 - 1e-12))
    np.testing.assert_allclose(steps["pressure_drop"][at], [r["pressureDrop"] for r in logged], rtol=1e-11)
    assert np.all(steps["courant_max"] > 0)


def test_no_gas_the_bed_settles(tmp_path):
    case = load_case(SMOKE, {"inlet_velocity": 0.0, "n_particles": 120, "packing_height": 1.0e-3,
                             "hamaker": 0.0, "end_time": 24e-3, "thermo_every": 4000, "dump_every": 0,
                             "cfd_write_every": 4000})
    summary = run(case, tmp_path / "run", echo=_quiet)
    assert summary["status"] == "complete", summary.get("messages")
    mean_vy = list(run_outputs.thermo_table((tmp_path / "run" / "dem" / "log.liggghts").read_text())["mean_vy"])
    # Falling (hindered: the gas has to pass up through the bed), then at rest on the bottom.
    assert min(mean_vy) < -0.02
    assert abs(mean_vy[-1]) < 2e-3, mean_vy
    assert summary["final"]["removed"] == 0


def test_two_dem_ranks_same_trajectories(tmp_path, smoke_run):
    out1, _ = smoke_run
    case = load_case(SMOKE, {"dem_ranks": 2, "end_time": 0.4e-3, "dump_every": 800})
    summary = run(case, tmp_path / "run2", echo=_quiet)
    assert summary["status"] == "complete", summary.get("messages")
    one = _dump_rows(out1)
    two = _dump_rows(tmp_path / "run2")
    for step in (800, 1600):
        assert np.array_equal(one[step][:, 0], two[step][:, 0])
        diff = np.abs(one[step][:, 1:3] - two[step][:, 1:3]).max()
        print(f"\n  step {step}: largest position difference 1 vs 2 DEM ranks {diff:.3g} m")
        assert diff < 1e-12, f"positions differ by {diff} m at step {step}"


def _run_dem(run_dir):
    """liggghts-pcdd on the run's generated input, one rank; the completed process."""
    return subprocess.run(mpirun_command(1, [str(paths.executable("liggghts-pcdd")), "-in", "in.liggghts",
                                             "-log", "log.liggghts"]),
                          cwd=run_dir / "dem", env=mpi_env(), capture_output=True, text=True,
                          errors="replace", timeout=300)


def _run_dem_against(tmp_path, case, serve, address):
    """The DEM side of `case` against a peer served by `serve(address)` in a thread."""
    run_dir = prepare_run(case, tmp_path / "run")
    (run_dir / "dem" / "in.liggghts").write_text(case.liggghts_input(address))
    result = {}

    def peer():
        try:
            result["value"] = serve()
        except Exception as e:  # reported by the test
            result["error"] = e

    t = threading.Thread(target=peer)
    t.start()
    dem = _run_dem(run_dir)
    t.join(60)
    return run_dir, dem, result


def _hello(case):
    return p.Hello(side="cfd", dem_dt=case.dem_dt, cfd_dt=case.cfd_dt, interval=case.interval,
                   domain=[0.0, case.width, 0.0, case.height, 0.0, case.diameter], grid=[case.nx, case.ny],
                   capacity=10**7, sends=p.CFD_SENDS)


def test_python_peer_replaces_pcddfoam(tmp_path):
    case = load_case(SMOKE, {"end_time": 1e-3})
    address = f"unix:{tmp_path}/py.sock"
    peer = ReferenceCfd(_hello(case), gas_velocity=(0.0, 3.0 / 0.9, 0.0))
    run_dir, dem, result = _run_dem_against(tmp_path, case, lambda: peer.serve(address, timeout=30), address)
    assert dem.returncode == 0, dem.stdout[-2000:]
    assert "error" not in result, result.get("error")
    assert result["value"] == 500
    table = run_outputs.thermo_table((run_dir / "dem" / "log.liggghts").read_text())
    assert table["mean_vy"][-1] > 0.1  # carried up by the prescribed gas


def test_crosscheck_paf_against_pcddfoam(tmp_path):
    case = load_case(SMOKE, {"end_time": 0.5e-3, "gas_log_every": 1})  # every step's momentumExchange line
    dem_address, cfd_address = f"unix:{tmp_path}/d.sock", f"unix:{tmp_path}/c.sock"
    run_dir = prepare_run(case, tmp_path / "run")
    env = paths.openfoam_env(mpi_env())
    cfd = subprocess.Popen(mpirun_command(1, [str(paths.executable("pcddFoam")), "-case", str(run_dir / "cfd"),
                                              "-couple", cfd_address, "-couplingTimeout", "30"]),
                           stdin=subprocess.DEVNULL, stdout=open(run_dir / "cfd" / "log.pcddFoam", "w"),
                           stderr=subprocess.STDOUT, env=env)
    csv_path = tmp_path / "crosscheck.csv"
    (run_dir / "dem" / "in.liggghts").write_text(case.liggghts_input(dem_address))
    result = {}
    t = threading.Thread(target=lambda: result.setdefault(
        "worst", crosscheck(dem_address, cfd_address, _hello(case), csv_path, timeout=30)))
    t.start()
    dem = _run_dem(run_dir)
    t.join(60)
    assert cfd.wait(30) == 0 and dem.returncode == 0
    rows = (csv_path.read_text().splitlines())
    assert len(rows) == 1 + 250
    print(f"\n  largest PAF difference pcddFoam vs reference kernels over 250 exchanges: {result['worst']:.3g}")
    assert result["worst"] < 1e-12
    # fed and removed particles were part of it (their volumes ramping in and out)
    ramps = read_log_records(run_dir / "cfd" / "log.pcddFoam", "momentumExchange")
    assert max(r["volumeRampingIn"] for r in ramps) > 0 and max(r["volumeFadingOut"] for r in ramps) > 0


def _code_pid(exe, run_dir, timeout=60):
    """The pid of `exe` (not its mpirun) belonging to this run, once the run
    is under way (the DEM log has a thermo row after step 0)."""
    deadline = time.monotonic() + timeout
    log = run_dir / "dem" / "log.liggghts"
    while time.monotonic() < deadline:
        started = log.exists() and len(thermo_rows(log.read_text(errors="replace"))) >= 2
        for pid in subprocess.run(["pgrep", "-f", f"^{exe}"], capture_output=True, text=True).stdout.split():
            try:
                cwd = os.readlink(f"/proc/{pid}/cwd")
                cmd = open(f"/proc/{pid}/cmdline").read()
            except OSError:
                continue
            if started and (str(run_dir) in cwd or str(run_dir) in cmd):
                return int(pid)
        time.sleep(0.1)
    raise AssertionError(f"no running {exe} for {run_dir}")


@pytest.mark.parametrize("victim", ["dem", "cfd"])
def test_kill_of_either_code_stops_the_other(tmp_path, victim):
    timeout = 5.0
    case = load_case(SMOKE, {"end_time": 0.2, "timeout": timeout, "dump_every": 0})
    run_dir = tmp_path / "run"
    box = {}
    t = threading.Thread(target=lambda: box.setdefault("summary", run(case, run_dir, echo=_quiet)))
    t.start()
    exe = paths.BUILD_BIN / ("liggghts-pcdd" if victim == "dem" else "pcddFoam")
    pid = _code_pid(exe, run_dir)  # mid-run
    os.kill(pid, signal.SIGKILL)
    killed = time.monotonic()
    t.join(timeout + 30)
    assert not t.is_alive(), "the launcher did not return"
    summary = box["summary"]
    assert summary["status"] == "failed"
    other = "cfd" if victim == "dem" else "dem"
    assert summary["exit_status"][victim] != 0 and summary["exit_status"][other] != 0
    assert time.monotonic() - killed < timeout + 5 + 5
    messages = " ".join(summary.get("messages", []))
    peer_name = "DEM side" if victim == "dem" else "CFD side"
    assert peer_name in messages, messages


def test_wrong_step_from_the_peer_is_detected(tmp_path):
    case = load_case(SMOKE, {"end_time": 0.2e-3, "timeout": 10.0})
    address = f"unix:{tmp_path}/bad.sock"

    class WrongStep(ReferenceCfd):
        def answer(self, frame):
            reply = super().answer(frame)
            if frame.step == 3:
                reply.step = 4  # misbehaving peer
            return reply

    peer = WrongStep(_hello(case))
    _, dem, result = _run_dem_against(tmp_path, case, lambda: peer.serve(address, timeout=10), address)
    assert dem.returncode != 0
    assert "the CFD side sent step 4, expected step 3" in dem.stdout
    assert "error" in result  # the peer was told and stopped too


def test_handshake_mismatch_is_refused_with_the_message(tmp_path):
    case = load_case(SMOKE, {"end_time": 0.2e-3, "timeout": 10.0})
    address = f"unix:{tmp_path}/hs.sock"
    hello = _hello(case)
    hello.grid = [case.nx, case.ny + 1]
    _, dem, result = _run_dem_against(tmp_path, case, lambda: ReferenceCfd(hello).serve(address, timeout=10),
                                      address)
    assert dem.returncode != 0
    assert "handshake refused: grid 4 x 17 vs 4 x 16" in dem.stdout


def test_tcp_transport_on_loopback(tmp_path):
    import socket
    with socket.socket() as s:  # a free port on the loopback address
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    case = load_case(SMOKE, {"end_time": 0.1e-3, "timeout": 10.0})
    address = f"tcp:127.0.0.1:{port}"
    peer = ReferenceCfd(_hello(case))
    _, dem, result = _run_dem_against(tmp_path, case, lambda: peer.serve(address, timeout=10), address)
    assert dem.returncode == 0, dem.stdout[-1500:]
    assert result.get("value") == 50


def test_bad_case_values_reported_at_once(tmp_path):
    from liggfoam.base.errors import CaseError
    (tmp_path / "case.toml").write_text('n_particles = 0\ncfd_dt = 3e-6\ndrag_model = "ergun"\ncfd_ranks = 2\n'
                                        'widht = 1.0\n')
    with pytest.raises(CaseError, match="widht: unknown key"):
        load_case(tmp_path)
    (tmp_path / "case.toml").write_text('n_particles = 0\ndrag_model = "ergun"\nhamaker = -1.0\n')
    with pytest.raises(CaseError) as info:
        load_case(tmp_path)
    text = str(info.value)
    for key in ("n_particles:", "drag_model:", "hamaker:"):
        assert key in text
    (tmp_path / "case.toml").write_text('cfd_dt = 3.1e-6\ncfd_ranks = 200\n')
    with pytest.raises(CaseError) as info:
        load_case(tmp_path)
    assert "cfd_dt:" in str(info.value) and "cfd_ranks:" in str(info.value)


def _checksums(folder):
    import hashlib
    return {str(f.relative_to(folder)): (hashlib.sha256(f.read_bytes()).hexdigest(), f.stat().st_mtime_ns)
            for f in sorted(folder.rglob("*")) if f.is_file()}


def test_existing_run_folder_is_kept(tmp_path, smoke_run):
    """Rerunning into a folder that holds a run, without --force, is refused
    (in-process and on the command line, exit 2) and changes nothing: every
    file's checksum and modification time are the same after."""
    out, _ = smoke_run
    before = _checksums(out)
    with pytest.raises(FileExistsError, match="already holds a run"):
        run(load_case(SMOKE), out, echo=_quiet)
    result = subprocess.run([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "run", str(SMOKE), "--out", str(out)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "--force" in result.stderr
    assert _checksums(out) == before


def _pcddfoam_listening(run_dir, address, timeout=10, schedule="lockstep"):
    env = paths.openfoam_env(mpi_env())
    log = open(run_dir / "cfd" / "log.pcddFoam", "w")
    return subprocess.Popen(mpirun_command(1, [str(paths.executable("pcddFoam")), "-case", str(run_dir / "cfd"),
                                               "-couple", address, "-couplingTimeout", str(timeout),
                                               "-couplingSchedule", schedule]),
                            stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=env)


def _dem_hello(case):
    h = _hello(case)
    return p.Hello(**{**h.__dict__, "side": "dem", "sends": p.DEM_SENDS, "capacity": 1000})


def test_python_dem_peer_against_pcddfoam(tmp_path):
    """A fixed bed from the Python DEM peer: pcddFoam answers every exchange,
    with the reference kernels' porosity (1e-12) and zero gas at the walls."""
    from liggfoam.models import kernels as k
    case = load_case(SMOKE, {"end_time": 0.1e-3})
    run_dir = prepare_run(case, tmp_path / "run")
    address = f"unix:{tmp_path}/f.sock"
    cfd = _pcddfoam_listening(run_dir, address)
    x, y = k.random_packing(150, case.width, case.height, case.diameter, seed=5)
    dem = FixedBedDem(_dem_hello(case), x, y, case.diameter / 2)
    replies = dem.run(address, exchanges=20, timeout=10)
    assert cfd.wait(30) == 0
    eps_ref, cell_ref = ReferenceCfd(_hello(case)).porosity(dem.frame(1))
    for reply in replies:
        np.testing.assert_allclose(reply.array("eps_field", 1), eps_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(reply.array("eps_cell", 1, 150), cell_ref, rtol=0, atol=1e-12)
    assert replies[-1].array("u", 3, 150)[:, 1].mean() > 1.0  # the gas flows up through the bed


@pytest.mark.parametrize("change, message", [
    ({"grid": [4, 17]}, "handshake refused: grid 4 x 17 vs 4 x 16"),
    ({"cfd_dt": 4e-6, "interval": 16}, "handshake refused: CFD step"),
])
def test_pcddfoam_refuses_a_bad_handshake(tmp_path, change, message):
    case = load_case(SMOKE, {"end_time": 0.1e-3})
    run_dir = prepare_run(case, tmp_path / "run")
    address = f"unix:{tmp_path}/h.sock"
    cfd = _pcddfoam_listening(run_dir, address)
    hello = p.Hello(**{**_dem_hello(case).__dict__, **change})
    from liggfoam.models import kernels as k
    x, y = k.random_packing(10, case.width, case.height, case.diameter, seed=5)
    # Both sides check; each refuses with the documented message.
    with pytest.raises(p.ProtocolError, match="handshake refused"):
        FixedBedDem(hello, x, y, case.diameter / 2).run(address, exchanges=2, timeout=10)
    assert cfd.wait(30) != 0
    assert message in (run_dir / "cfd" / "log.pcddFoam").read_text(errors="replace")


def test_pcddfoam_detects_a_wrong_step(tmp_path):
    case = load_case(SMOKE, {"end_time": 0.1e-3})
    run_dir = prepare_run(case, tmp_path / "run")
    address = f"unix:{tmp_path}/w.sock"
    cfd = _pcddfoam_listening(run_dir, address)
    from liggfoam.models import kernels as k
    x, y = k.random_packing(10, case.width, case.height, case.diameter, seed=5)

    class Skips(FixedBedDem):
        def frame(self, step):
            f = super().frame(step)
            if step == 3:
                f.step = 5  # skips two exchanges
            return f

    with pytest.raises(p.ProtocolError, match="the DEM side sent step 5, expected step 3"):
        Skips(_dem_hello(case), x, y, case.diameter / 2).run(address, exchanges=5, timeout=10)
    assert cfd.wait(30) != 0


def test_two_cfd_ranks_same_trajectories(tmp_path, smoke_run):
    """pcddFoam decomposed into two slabs of cell rows: the master holds the
    socket, every rank its cells. Against one rank the particles agree to
    the pressure solver's tolerance (1e-10) over the first 1600 DEM steps:
    positions within 1e-9 m, velocities within 1e-5 m/s (measured 1.5e-10 m,
    7e-7 m/s)."""
    out1, _ = smoke_run
    case = load_case(SMOKE, {"cfd_ranks": 2, "end_time": 0.4e-3, "dump_every": 800})
    summary = run(case, tmp_path / "run", echo=_quiet)
    assert summary["status"] == "complete", summary.get("messages")
    assert "Finalising parallel run" in (tmp_path / "run" / "cfd" / "log.pcddFoam").read_text()
    one = _dump_rows(out1)
    two = _dump_rows(tmp_path / "run")
    for step in (800, 1600):
        assert np.array_equal(one[step][:, 0], two[step][:, 0])
        dx = np.abs(one[step][:, 1:3] - two[step][:, 1:3]).max()
        dv = np.abs(one[step][:, 3:5] - two[step][:, 3:5]).max()
        print(f"\n  step {step}: 1 vs 2 CFD ranks: positions {dx:.3g} m, velocities {dv:.3g} m/s")
        assert dx < 1e-9 and dv < 1e-5


@pytest.mark.parametrize("how", ["SIGTERM", "SIGINT twice", "SIGKILL"])
def test_stopping_liggfoam_run_stops_both_codes(tmp_path, how):
    # SIGTERM: a clean stop at the next exchange, with a checkpoint
    # ("stopped", exit 1). A second signal while it stops: both codes
    # killed ("interrupted"). SIGKILL (no chance to clean up): the codes
    # still die with it.
    out = tmp_path / "run"
    proc = subprocess.Popen([str(paths.ROOT / ".venv" / "bin" / "liggfoam"), "run", str(SMOKE), "--out", str(out),
                             "--end-time", "0.2"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log = out / "dem" / "log.liggghts"
    deadline = time.monotonic() + 120
    while not (log.exists() and len(run_outputs.thermo_table(log.read_text(errors="replace")).get("step", [])) >= 2):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.2)
    if how == "SIGINT twice":
        proc.send_signal(signal.SIGINT)
        time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
    else:
        proc.send_signal(getattr(signal, how))
    assert proc.wait(30) != 0
    deadline = time.monotonic() + 20
    while processes_of(out):
        assert time.monotonic() < deadline, "a code of the stopped run is still running"
        time.sleep(0.2)
    text = proc.stdout.read()
    if how == "SIGTERM":
        summary = json.loads((out / "summary.json").read_text())
        assert summary["status"] == "stopped" and summary["exit_status"] == {"dem": 0, "cfd": 0}
        assert summary["newest_checkpoint"]["dem_step"] == summary["final"]["step"]
        assert "SIGTERM: stopping at the next exchange with a checkpoint" in text
        assert f"continue with: liggfoam run --resume {out}" in text
    elif how == "SIGINT twice":
        assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
        assert "SIGINT while stopping: both codes killed" in text


# --- the overlapped schedule (coupling/PROTOCOL.md, Schedules) -------------------------

def test_overlapped_pcddfoam_sends_the_lockstep_gas_one_exchange_later(tmp_path):
    """A fixed bed with a force on the gas: on the overlapped schedule
    pcddFoam answers with step 0 (the initial gas) first, then with exactly
    (bit for bit) the gas of the lockstep schedule's steps 1 .. n."""
    from liggfoam.models import kernels as k
    case = load_case(SMOKE, {"end_time": 0.1e-3})
    x, y = k.random_packing(150, case.width, case.height, case.diameter, seed=5)
    force = np.tile([0.0, -2e-9, 0.0], (150, 1))
    replies = {}
    for schedule in ("lockstep", "overlapped"):
        run_dir = prepare_run(case, tmp_path / schedule)
        address = f"unix:{tmp_path}/{schedule}.sock"
        cfd = _pcddfoam_listening(run_dir, address, schedule=schedule)
        hello = p.Hello(**{**_dem_hello(case).__dict__, "schedule": schedule})
        dem = FixedBedDem(hello, x, y, case.diameter / 2, force)
        replies[schedule] = dem.run(address, exchanges=20, timeout=10)
        assert cfd.wait(30) == 0
    lock, over = replies["lockstep"], replies["overlapped"]
    assert [r.step for r in lock] == list(range(1, 21))
    assert [r.step for r in over] == list(range(0, 21))
    for a, b in zip(lock, over[1:]):
        for name in ("u", "gradp", "eps_cell", "eps_field"):
            assert np.array_equal(a.find(name).data, b.find(name).data), (name, a.step)
    # Step 0 is the gas before any step: not that of step 1.
    assert not np.array_equal(over[0].find("u").data, lock[0].find("u").data)


class _StepGas(ReferenceCfd):
    """A gas that changes with the step: u_y = 0.2 + 0.002 (step - shift) m/s
    (slow enough that no particle leaves in the test's 200 steps)."""

    def __init__(self, hello, shift):
        super().__init__(hello)
        self.shift = shift

    def gas_at(self, frame, step):
        u = np.zeros((frame.count, 3))
        u[:, 1] = 0.2 + 0.002 * (step - self.shift)
        return u, np.zeros((frame.count, 3))


def test_overlapped_dem_runs_each_interval_with_the_previous_gas(tmp_path):
    """liggghts-pcdd on the overlapped schedule against a gas that changes
    every step gives, bit for bit, the trajectories of the lockstep schedule
    against the same gas delayed by one step: the DEM advances [t_n, t_n+1]
    with the gas of step n - 1 (for n = 1, the initial gas). (Particles fed
    after a removal would get their first gas one exchange later on the
    overlapped schedule: none leaves here.)"""
    base = load_case(SMOKE, {"end_time": 0.4e-3})
    runs = {}
    for schedule, shift in (("overlapped", 0), ("lockstep", 1), ("lockstep", 0)):
        case = load_case(SMOKE, {"end_time": 0.4e-3, "coupling_schedule": schedule})
        name = f"{schedule}{shift}"
        address = f"unix:{tmp_path}/{name}.sock"
        hello = p.Hello(**{**_hello(base).__dict__, "schedule": schedule})
        peer = _StepGas(hello, shift)
        run_dir, dem, result = _run_dem_against(tmp_path / name, case, lambda: peer.serve(address, timeout=30),
                                                address)
        assert dem.returncode == 0, dem.stdout[-2000:]
        assert "error" not in result, result.get("error")
        runs[name] = _dump_rows(run_dir)
        assert run_outputs.inventory_series(run_dir)["removed"][-1] == 0
    for step in (800, 1600):
        a, b = runs["overlapped0"][step], runs["lockstep1"][step]
        assert np.array_equal(a, b), f"step {step}: largest difference {np.abs(a - b).max()}"
    # ... and the lag shows: without the delay the trajectories differ.
    assert not np.array_equal(runs["overlapped0"][1600], runs["lockstep0"][1600])


def test_overlapped_smoke_run_matches_lockstep(tmp_path, smoke_run):
    """The whole smoke case on the overlapped schedule: complete, the same
    particles, and the results of the lockstep run within the lag's effect
    (measured: the four G_s windows equal, mean v_y within 0.3 %, positions
    within 0.12 d before the first particle leaves): G_s per window within
    10 % + 1 particle, mean v_y of every snapshot within 2 %."""
    out_lock, _ = smoke_run
    summary = run(load_case(SMOKE, {"coupling_schedule": "overlapped"}), tmp_path / "run", echo=_quiet)
    assert summary["status"] == "complete", summary.get("messages")
    assert "schedule overlapped" in (tmp_path / "run" / "dem" / "in.liggghts").read_text()
    flux = {name: run_outputs.flux_series(folder) for name, folder in (("lock", out_lock), ("over", tmp_path / "run"))}
    one_particle = flux["lock"]["G_s"][0] / max(flux["lock"]["particles_removed"][0], 1)
    for a, b in zip(flux["lock"]["G_s"], flux["over"]["G_s"]):
        assert abs(a - b) <= 0.10 * a + one_particle, (a, b)
    lock, over = _dump_rows(out_lock), _dump_rows(tmp_path / "run")
    assert sorted(lock) == sorted(over)
    for step in sorted(lock)[1:]:
        assert len(lock[step]) == len(over[step])
        vy_lock, vy_over = lock[step][:, 4].mean(), over[step][:, 4].mean()
        assert abs(vy_over - vy_lock) <= 0.02 * abs(vy_lock), (step, vy_lock, vy_over)


def test_shared_memory_frames_equal_socket_frames(tmp_path, smoke_run):
    """On a Unix socket the two codes put their frames in shared memory (a
    doorbell through the socket); over TCP the frames go through the
    socket. The trajectories are the same bit for bit."""
    import socket
    out_shm, _ = smoke_run
    assert "(frames in shared memory)" in (out_shm / "dem" / "log.liggghts").read_text()
    assert "frames in shared memory" in (out_shm / "cfd" / "log.pcddFoam").read_text()
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    case = load_case(SMOKE, {"end_time": 0.4e-3})
    run_dir = prepare_run(case, tmp_path / "run")
    address = f"tcp:127.0.0.1:{port}"
    (run_dir / "dem" / "in.liggghts").write_text(case.liggghts_input(address))
    cfd = _pcddfoam_listening(run_dir, address)
    dem = _run_dem(run_dir)
    assert dem.returncode == 0 and cfd.wait(30) == 0, dem.stdout[-1500:]
    assert "(frames through the socket)" in (run_dir / "dem" / "log.liggghts").read_text()
    shm, stream = _dump_rows(out_shm), _dump_rows(run_dir)
    for step in (800, 1600):
        assert np.array_equal(shm[step], stream[step]), step
