"""Running a coupled case: the run folder, both codes under mpirun, the
progress line, the failure rules, and summary.json.

Run folder: inputs.json (the inputs as run), dem/ (in.liggghts,
log.liggghts, outlet_flux.csv, outlet_removed.csv, dump/particles_STEP.txt),
cfd/ (the OpenFOAM case, log.pcddFoam, postProcessing/porosityProbes.csv),
vtk/ (ParaView files, converted while the run goes), summary.json. The CFD side listens on a Unix socket
and the DEM side connects. If either code exits non-zero, the other gets
timeout + 5 s to notice (it does, through the socket) before it is killed;
summary.json says "status": "failed" and both exit codes.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict
from pathlib import Path

from . import checkpoints, disk_space, paths, run_files, vtk_output
from .atomic_files import write_text
from .case import STOP_FILE, RunCase
from .foam_case import decompose_case, mesh_case, write_case
from .mpi import mpi_env, mpirun_command


def prepare_run(case: RunCase, run_dir: Path, *, force: bool = False) -> Path:
    """Create the run folder: inputs, OpenFOAM case (meshed), LIGGGHTS input."""
    case.validate()
    run_dir = Path(run_dir).resolve()
    if run_dir.exists() and any(run_dir.iterdir()):
        if not force:
            raise FileExistsError(f"{run_dir} already holds a run and is kept (--force replaces it)")
        ensure_idle(run_dir)
        shutil.rmtree(run_dir)
    problem = disk_space.room_problem(case, run_dir)
    if problem:
        raise disk_space.RoomError(problem)
    (run_dir / "dem" / "dump").mkdir(parents=True)
    (run_dir / "dem" / "checkpoints").mkdir()
    (run_dir / "inputs.json").write_text(json.dumps(asdict(case), indent=1) + "\n")
    write_case(run_dir / "cfd", case.gas_case())
    mesh_case(run_dir / "cfd")
    if case.cfd_ranks > 1:
        decompose_case(run_dir / "cfd")
    return run_dir


def run_state(case: RunCase, run_dir: Path) -> str:
    """'new' (no run there), 'complete' (a finished run of these inputs),
    'incomplete' (a run of these inputs that failed or was cut short), or
    'different' (a run of other inputs)."""
    run_dir = Path(run_dir)
    if not run_dir.exists() or not any(run_dir.iterdir()):
        return "new"
    try:
        inputs = json.loads((run_dir / "inputs.json").read_text())
    except (OSError, ValueError):
        return "different"
    if inputs != json.loads(json.dumps(asdict(case))):
        return "different"
    try:
        status = json.loads((run_dir / "summary.json").read_text()).get("status")
    except (OSError, ValueError):
        status = None
    return "complete" if status == "complete" else "incomplete"


def set_aside(run_dir: Path, label: str = "incomplete") -> Path:
    """Rename a run folder to NAME.LABEL-K (kept, never deleted)."""
    run_dir = Path(run_dir)
    k = 1
    while (target := run_dir.with_name(f"{run_dir.name}.{label}-{k}")).exists():
        k += 1
    run_dir.rename(target)
    return target


def run_if_needed(case: RunCase, run_dir: Path, *, echo=print) -> dict | None:
    """Run unless a complete run of the same inputs is there (then None). An
    unfinished run of the same inputs goes on from its newest complete
    checkpoint if it has one (liggfoam.resume); otherwise it, or a run of
    other inputs (an older case file or toolkit), is set aside first and
    the case run again; nothing is deleted."""
    state = run_state(case, run_dir)
    if state == "complete":
        echo(f"{run_dir}: complete run of these inputs, skipped")
        return None
    if state != "new":
        ensure_idle(run_dir)
    if state == "incomplete":
        from .resume import resume  # resume builds on this module
        checkpoints.write_manifests(run_dir, case, settled_only=True, ended=True)
        if checkpoints.newest_complete(run_dir)[0]:
            echo(f"{run_dir}: unfinished run, resumed from its newest checkpoint")
            return resume(run_dir, echo=echo)
    if state == "different":
        echo(f"{run_dir}: a run of other inputs, kept as {set_aside(run_dir, 'other-inputs')}; running")
    elif state == "incomplete":
        echo(f"{run_dir}: unfinished run kept as {set_aside(run_dir)}; running again")
    return run(case, run_dir, echo=echo)


def _socket_address(run_dir: Path) -> str:
    # Unix socket paths are limited to 107 bytes: fall back to a short one.
    path = run_dir / "coupling.sock"
    if len(str(path)) > 100:
        path = Path(tempfile.mkdtemp(prefix="lf-")) / "s"
    return f"unix:{path}"


def die_with_parent() -> None:
    # Linux: the child gets SIGTERM when the process that started it dies,
    # even by SIGKILL, so no code is left running without its launcher.
    import ctypes
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class Stopped(Exception):
    """SIGTERM or SIGINT arrived: stop both codes, keep what they wrote."""


class RunBusy(RuntimeError):
    """Another launcher is running in this run folder."""


@contextlib.contextmanager
def run_lock(run_dir: Path):
    """Held while a launcher runs in `run_dir` (released by the kernel if it dies)."""
    with open(Path(run_dir) / ".lock", "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunBusy(f"{run_dir}: another liggfoam run is going on in it") from None
        yield


def ensure_idle(run_dir: Path) -> None:
    """RunBusy if a launcher is running in `run_dir` (nothing may move it)."""
    if (Path(run_dir) / ".lock").exists():
        with run_lock(run_dir):
            pass


RESUMES_FILE = "resumes.json"  # every resume of a run folder, oldest first (liggfoam.resume)


def resume_history(run_dir: Path) -> list[dict]:
    """Every resume of this run folder so far, oldest first (written when
    each began, so that a resumed run killed in turn still counts)."""
    try:
        return json.loads((Path(run_dir) / RESUMES_FILE).read_text())
    except (OSError, ValueError):
        return []


def _raise_stopped(signum, _frame):
    raise Stopped(signal.Signals(signum).name)


def _kill_group(proc: subprocess.Popen) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(3)
            return
        except subprocess.TimeoutExpired:
            continue


def parse_dem_log(text: str) -> dict:
    """The last thermo row of a run's LIGGGHTS log, lambda, and the loop
    time summed over the log's runs (a checkpointed run is several)."""
    out = {}
    table = run_files.thermo_table(text)
    if table and len(table["step"]):
        last = {k: float(v[-1]) for k, v in table.items()}
        out.update(step=int(last["step"]), time=last["time"], particles=int(last["particles"]),
                   removed=int(last["removed"]), fed=int(last["fed"]), last_G_s=last["last_G_s"],
                   mean_vy=last["mean_vy"], exchanges=int(last["exchanges"]), exchange_wait_s=last["wait_s"],
                   exchange_pack_s=last["pack_s"], dem_cpu_s=last["cpu_s"])
        if "virtual" in table:
            out["virtual_mean"] = float(table["virtual"].mean())
            out["virtual_max"] = int(table["virtual"].max())
    lam = re.search(r"fix pcdd/drag: lambda = (\S+)", text)
    if lam:
        out["lambda"] = float(lam.group(1))
    plain = re.search(r"fix pcdd/drag: without virtual particles lambda = (\S+)", text)
    if plain:
        out["lambda_without_virtual"] = float(plain.group(1))
    loops = re.findall(r"Loop time of (\S+) on \d+ procs for \d+ steps", text)
    if loops:
        out["dem_loop_s"] = sum(map(float, loops))
    return out


_DEM_PHASES = re.compile(r"^fix (\S+) timing: (.*)$", re.MULTILINE)
# LIGGGHTS's own breakdown of the loop ("Pair  time (%) = 0.55 (22.9)"); its
# "Other" holds every fix, the toolkit's (timed above) and the stock ones.
_LIGGGHTS_PHASES = re.compile(r"^(Pair|Neigh|Comm|Outpt|Other) +time \(%\) = (\S+)", re.MULTILINE)
_LIGGGHTS_NAMES = {"Pair": "pair forces", "Neigh": "neighbour lists", "Comm": "communication",
                   "Outpt": "output", "Other": "other (integration and all fixes)"}
_CFD_PHASES = re.compile(r"^pcddFoam timing: (.*) \(\d+ steps\)$", re.MULTILINE)
_PHASE = re.compile(r"\s*([^,]+?) (\S+) s(?: \(\d+ calls\))?$")


def parse_phases(dem_text: str, cfd_text: str) -> dict:
    """Seconds per phase of both codes, from their timing lines: DEM keys are
    'FIX PHASE' (the toolkit's fixes) and 'liggghts PART' (LIGGGHTS's own
    loop breakdown), summed over the log's runs; CFD keys pcddFoam's
    phases (its last timing line: one per process)."""
    def parse(body):
        out = {}
        for part in body.split(","):
            m = _PHASE.match(part)
            if m:
                out[m.group(1).strip()] = float(m.group(2))
        return out
    dem: dict[str, float] = {}
    for fix, body in _DEM_PHASES.findall(dem_text):
        for k, v in parse(body).items():
            dem[f"{fix} {k}"] = dem.get(f"{fix} {k}", 0.0) + v
    for name, seconds in _LIGGGHTS_PHASES.findall(dem_text):
        key = f"liggghts {_LIGGGHTS_NAMES[name]}"
        dem[key] = dem.get(key, 0.0) + float(seconds)
    cfd = _CFD_PHASES.findall(cfd_text)
    return {"dem": dem, "cfd": parse(cfd[-1]) if cfd else {}}


def _progress(case: RunCase, dem_log: Path, started: float, start_step: int = 0) -> str:
    try:
        info = parse_dem_log(dem_log.read_text(errors="replace"))
    except FileNotFoundError:
        return "starting"
    if "time" not in info:
        return "starting (handshake, set-up)"
    elapsed = time.monotonic() - started
    frac = info["time"] / case.end_time
    rate = (info["step"] - start_step) / elapsed if elapsed > 0 else 0.0
    eta = (case.dem_steps - info["step"]) / rate if rate > 0 else float("inf")
    bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
    return (f"[{bar}] t = {info['time']:.4g}/{case.end_time:.4g} s, {rate:.0f} DEM steps/s, "
            f"ETA {eta:.0f} s, {info['particles']} particles, last G_s {info['last_G_s']:.3g} kg/m2s")


def run(case: RunCase, run_dir: Path, *, force: bool = False, echo=print) -> dict:
    """Prepare and run a coupled case; returns the summary (also in summary.json)."""
    run_dir = prepare_run(case, run_dir, force=force)
    return execute(case, run_dir, echo=echo)


def execute(case: RunCase, run_dir: Path, *, resume_from: dict | None = None, echo=print,
            locked: bool = False) -> dict:
    """Run both codes in a prepared run folder, from the start or (resume_from:
    a checkpoint's manifest) from a checkpoint; write summary.json.

    SIGTERM or SIGINT asks for a clean stop: the DEM stops at its next
    exchange with a checkpoint (the STOP file), a second one kills both.
    A disk filling up does the same after freeing the held reserve.
    `locked`: the caller holds run_lock(run_dir)."""
    run_dir = Path(run_dir)
    if locked:
        return _execute(case, run_dir, resume_from, echo)
    with run_lock(run_dir):
        return _execute(case, run_dir, resume_from, echo)


def _execute(case: RunCase, run_dir: Path, resume_from: dict | None, echo) -> dict:
    address = _socket_address(run_dir)
    stop_file = run_dir / STOP_FILE
    stop_file.unlink(missing_ok=True)  # a request already honoured
    dem_input = (case.liggghts_input(address) if resume_from is None else
                 case.resumed_liggghts_input(address, f"checkpoints/dem.{resume_from['dem_step']}.restart"))
    (run_dir / "dem" / "in.liggghts").write_text(dem_input)
    env = paths.openfoam_env(mpi_env())
    cfd_log = run_dir / "cfd" / "log.pcddFoam"
    dem_log = run_dir / "dem" / "log.liggghts"
    echo(f"run folder {run_dir}; {case.dem_ranks} DEM rank(s), {case.cfd_ranks} CFD rank(s), "
         f"each mpirun with --bind-to none (own cores)"
         + (f"; resumed from the checkpoint of DEM step {resume_from['dem_step']} (t = {resume_from['cfd_time']} s)"
            if resume_from else ""))
    output = disk_space.expected_output(case)
    echo(f"expected output {output['total'] / disk_space.MB:.1f} MB ({disk_space.describe(output)}); "
         f"{disk_space.free_bytes(run_dir) / disk_space.MB:.0f} MB free")
    started = time.monotonic()
    cfd_cmd = mpirun_command(case.cfd_ranks, [str(paths.executable("pcddFoam")), "-case", str(run_dir / "cfd"),
                                              "-couple", address, "-couplingTimeout", repr(case.timeout),
                                              "-couplingSchedule", case.coupling_schedule]
                             + (["-parallel"] if case.cfd_ranks > 1 else []))
    # A resumed run appends to the log (its input's first line opens it).
    dem_cmd = mpirun_command(case.dem_ranks, [str(paths.executable("liggghts-pcdd")), "-in", "in.liggghts",
                                              "-log", "none" if resume_from else "log.liggghts",
                                              "-screen", "none"])
    mode = "a" if resume_from else "w"
    with open(cfd_log, mode) as cfd_out, open(run_dir / "dem" / "screen.txt", mode) as dem_out:
        cfd = subprocess.Popen(cfd_cmd, stdin=subprocess.DEVNULL, stdout=cfd_out, stderr=subprocess.STDOUT,
                               env=env, start_new_session=True, preexec_fn=die_with_parent)
        dem = subprocess.Popen(dem_cmd, cwd=run_dir / "dem", stdin=subprocess.DEVNULL, stdout=dem_out,
                               stderr=subprocess.STDOUT, env=env,
                               start_new_session=True, preexec_fn=die_with_parent)
        procs = {"dem": dem, "cfd": cfd}
        codes: dict[str, int | None] = {"dem": None, "cfd": None}
        first_failure = None
        last_echo = last_vtk = 0.0
        tty = sys.stdout.isatty()
        previous = {}
        stop_reason = ""   # why a clean stop was asked for
        stopping_on_signal = False  # then a second signal kills both codes
        stop_deadline = None
        killed = ""        # why both codes were killed
        reserve = disk_space.reserve_bytes(case)
        # Room kept for the summary, the stop's checkpoint and the last
        # ParaView files, freed if the disk fills (other programs may fill
        # it faster than we look).
        held = disk_space.Held(run_dir / ".disk_reserve", disk_space.held_bytes(case))

        def ask_to_stop(reason, *, disk=False):
            # disk: the held file's room is for the stop's checkpoint
            nonlocal stop_reason, stopping_on_signal, stop_deadline
            if disk:
                held.release()
            stop_reason, stopping_on_signal = reason, not disk
            stop_file.touch()
            stop_deadline = time.monotonic() + case.timeout + 30
            echo(f"\n{reason}: stopping at the next exchange with a checkpoint"
                 + (" (again to stop at once)" if stopping_on_signal else ""))

        if threading.current_thread() is threading.main_thread():
            previous = {sig: signal.signal(sig, _raise_stopped) for sig in (signal.SIGTERM, signal.SIGINT)}
        try:
            while any(c is None for c in codes.values()):
                try:
                    for side, proc in procs.items():
                        if codes[side] is None and proc.poll() is not None:
                            codes[side] = proc.returncode
                            if proc.returncode != 0 and first_failure is None:
                                first_failure = time.monotonic()
                                echo(f"\n{side} exited with status {proc.returncode}; waiting up to "
                                     f"{case.timeout + 5:.0f} s for the other side to stop")
                    now = time.monotonic()
                    late = ((first_failure is not None and now - first_failure > case.timeout + 5)
                            or (stop_deadline is not None and now > stop_deadline))
                    if late:
                        for side, proc in procs.items():
                            if codes[side] is None:
                                echo(f"{side} did not stop: killed")
                                _kill_group(proc)
                                codes[side] = proc.returncode if proc.returncode is not None else -9
                        continue
                    if now - last_echo > (1.0 if tty else 10.0):
                        line = _progress(case, dem_log, started, resume_from["dem_step"] if resume_from else 0)
                        echo(("\r" + line) if tty else line, **({"end": "", "flush": True} if tty else {}))
                        last_echo = now
                    free = disk_space.free_bytes(run_dir)  # statvfs: cheap at every look
                    if free < reserve and not stop_reason:
                        ask_to_stop(f"disk: {free / disk_space.MB:.1f} MB free in {run_dir}, below the "
                                    f"{reserve / disk_space.MB:.1f} MB reserve", disk=True)
                    if now - last_vtk > 5.0 and not stop_reason:
                        try:
                            _convert_outputs(run_dir, case, echo)  # ParaView files while the run goes
                            checkpoints.write_manifests(run_dir, case, settled_only=True)
                        except OSError as e:
                            ask_to_stop(f"disk: writing the ParaView files or a checkpoint manifest failed: {e}",
                                        disk=True)
                        last_vtk = time.monotonic()
                    time.sleep(0.2)
                except (KeyboardInterrupt, Stopped) as why:
                    if stopping_on_signal:
                        killed = f"{why or 'SIGINT'} while stopping"
                        break
                    ask_to_stop(str(why) or "SIGINT")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            for proc in procs.values():
                if proc.poll() is None:
                    _kill_group(proc)
            codes = {side: proc.returncode for side, proc in procs.items()}
            if killed:
                echo(f"\n{killed}: both codes killed")
    stop_file.unlink(missing_ok=True)
    if address.startswith("unix:") and Path(address[5:]).exists():
        Path(address[5:]).unlink()
    wall = time.monotonic() - started
    dem_text = dem_log.read_text(errors="replace") if dem_log.exists() else ""
    dem_info = parse_dem_log(dem_text)
    cfd_text = cfd_log.read_text(errors="replace")
    cfd_exec = re.findall(r"ExecutionTime = (\S+) s", cfd_text)
    exchange_cfd = re.findall(r"demLink: (\d+) exchanges, (\S+) s receiving and sending, of which (\S+) s "
                              r"interpolating", cfd_text)
    exchange_cfd = exchange_cfd[-1] if exchange_cfd else None
    ok = codes["dem"] == 0 and codes["cfd"] == 0
    stopped = ok and dem_info.get("step") != case.dem_steps
    status = ("stopped" if stopped else "complete") if ok else ("interrupted" if killed else "failed")
    summary = {
        "status": status,
        "case": case.name,
        "exit_status": codes,
        "inputs": asdict(case),
        "lambda": dem_info.get("lambda"),
        "lambda_without_virtual": dem_info.get("lambda_without_virtual"),
        "virtual_particles": {"mean": dem_info.get("virtual_mean"), "max": dem_info.get("virtual_max")},
        "final": {k: dem_info.get(k) for k in ("step", "time", "particles", "removed", "fed", "mean_vy",
                                               "last_G_s", "exchanges")},
        # Timings are those of this process pair (a resumed run: since the resume).
        "timings_s": {
            "wall": wall,
            "dem_loop": dem_info.get("dem_loop_s"),
            "dem_waiting_for_cfd": dem_info.get("exchange_wait_s"),
            "dem_packing": dem_info.get("exchange_pack_s"),
            "cfd_execution": float(cfd_exec[-1]) if cfd_exec else None,
            "cfd_exchange_io": float(exchange_cfd[1]) if exchange_cfd else None,
            "cfd_interpolation": float(exchange_cfd[2]) if exchange_cfd else None,
            "phases": parse_phases(dem_text, cfd_text),
        },
        "logs": {"dem": str(dem_log), "cfd": str(cfd_log)},
    }
    if stop_reason:
        summary["stop_reason"] = stop_reason
    if not ok or stopped:
        summary["messages"] = ([stop_reason] if stop_reason else []) + _error_lines(
            dem_log, run_dir / "dem" / "screen.txt", cfd_log)
    held.release()
    checkpoints.write_manifests(run_dir, case, settled_only=not ok, ended=True)
    newest, _ = checkpoints.newest_complete(run_dir)
    summary["newest_checkpoint"] = newest and {k: newest[k] for k in ("dem_step", "cfd_time")}
    summary["resumed"] = resume_history(run_dir)
    if status != "complete" and newest:
        summary["resume_with"] = f"liggfoam run --resume {run_dir}"
    write_text(run_dir / "summary.json", json.dumps(summary, indent=1) + "\n")  # never half a summary
    _convert_outputs(run_dir, case, echo)  # the last snapshots, now complete
    echo(f"\n{summary['status']}: DEM exit {codes['dem']}, CFD exit {codes['cfd']}; {run_dir / 'summary.json'}"
         + (f"\ncontinue with: {summary['resume_with']}" if "resume_with" in summary else ""))
    return summary


def _convert_outputs(run_dir: Path, case: RunCase, echo) -> None:
    try:
        vtk_output.convert_new(run_dir, case)
    except (OSError, ValueError) as error:  # a VTK problem must not stop the run
        echo(f"\nVTK conversion: {error}")


def _error_lines(*logs: Path) -> list[str]:
    lines = []
    for log in logs:
        if log.exists():
            for line in log.read_text(errors="replace").splitlines():
                if "ERROR" in line or "FOAM FATAL" in line or "couple/socket" in line or "coupling, exchange" in line:
                    lines.append(f"{log.name}: {line.strip()}")
    return lines[-10:]
