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
from .case import RunCase
from .foam_case import decompose_case, mesh_case, write_case
from .mpi import mpi_env, mpirun_command


def prepare_run(case: RunCase, run_dir: Path, *, force: bool = False) -> Path:
    """Create the run folder: inputs, OpenFOAM case (meshed), LIGGGHTS input."""
    case.validate()
    run_dir = Path(run_dir).resolve()
    if run_dir.exists() and any(run_dir.iterdir()):
        if not force:
            raise FileExistsError(f"{run_dir} already holds a run and is kept (--force replaces it)")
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
    unfinished run of the same inputs, or a run of other inputs (an older
    case file or toolkit), is set aside first; nothing is deleted."""
    state = run_state(case, run_dir)
    if state == "complete":
        echo(f"{run_dir}: complete run of these inputs, skipped")
        return None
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


class DiskFull(Exception):
    """The disk fell below the reserve while the run went: stop both codes."""


class Stopped(Exception):
    """SIGTERM or SIGINT arrived: stop both codes, keep what they wrote."""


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
    """The last thermo row of a run's LIGGGHTS log and lambda."""
    out = {}
    table = run_files.thermo_table(text)
    if table and len(table["step"]):
        last = {k: float(v[-1]) for k, v in table.items()}
        out.update(step=int(last["step"]), time=last["time"], particles=int(last["particles"]),
                   removed=int(last["removed"]), fed=int(last["fed"]), last_G_s=last["last_G_s"],
                   mean_vy=last["mean_vy"], exchanges=int(last["exchanges"]), exchange_wait_s=last["wait_s"],
                   exchange_pack_s=last["pack_s"], dem_cpu_s=last["cpu_s"])
        if "waiting" in last:
            out["waiting"] = int(last["waiting"])
    lam = re.search(r"fix pcdd/drag: lambda = (\S+)", text)
    if lam:
        out["lambda"] = float(lam.group(1))
    loop = re.search(r"Loop time of (\S+) on \d+ procs for (\d+) steps", text)
    if loop:
        out["dem_loop_s"] = float(loop.group(1))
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
    loop breakdown), CFD keys pcddFoam's phases."""
    def parse(body):
        out = {}
        for part in body.split(","):
            m = _PHASE.match(part)
            if m:
                out[m.group(1).strip()] = float(m.group(2))
        return out
    dem = {}
    for fix, body in _DEM_PHASES.findall(dem_text):
        dem.update({f"{fix} {k}": v for k, v in parse(body).items()})
    for name, seconds in _LIGGGHTS_PHASES.findall(dem_text):  # the last run's rows win
        dem[f"liggghts {_LIGGGHTS_NAMES[name]}"] = float(seconds)
    cfd = _CFD_PHASES.findall(cfd_text)
    return {"dem": dem, "cfd": parse(cfd[-1]) if cfd else {}}


def _progress(case: RunCase, dem_log: Path, started: float) -> str:
    try:
        info = parse_dem_log(dem_log.read_text(errors="replace"))
    except FileNotFoundError:
        return "starting"
    if "time" not in info:
        return "starting (handshake, set-up)"
    elapsed = time.monotonic() - started
    frac = info["time"] / case.end_time
    rate = info["step"] / elapsed if elapsed > 0 else 0.0
    eta = (case.dem_steps - info["step"]) / rate if rate > 0 else float("inf")
    bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
    return (f"[{bar}] t = {info['time']:.4g}/{case.end_time:.4g} s, {rate:.0f} DEM steps/s, "
            f"ETA {eta:.0f} s, {info['particles']} particles, last G_s {info['last_G_s']:.3g} kg/m2s")


def run(case: RunCase, run_dir: Path, *, force: bool = False, echo=print) -> dict:
    """Prepare and run a coupled case; returns the summary (also in summary.json)."""
    run_dir = prepare_run(case, run_dir, force=force)
    address = _socket_address(run_dir)
    (run_dir / "dem" / "in.liggghts").write_text(case.liggghts_input(address))
    env = paths.openfoam_env(mpi_env())
    cfd_log = run_dir / "cfd" / "log.pcddFoam"
    dem_log = run_dir / "dem" / "log.liggghts"
    echo(f"run folder {run_dir}; {case.dem_ranks} DEM rank(s), {case.cfd_ranks} CFD rank(s), "
         f"each mpirun with --bind-to none (own cores)")
    output = disk_space.expected_output(case)
    echo(f"expected output {output['total'] / disk_space.MB:.1f} MB ({disk_space.describe(output)}); "
         f"{disk_space.free_bytes(run_dir) / disk_space.MB:.0f} MB free")
    started = time.monotonic()
    cfd_cmd = mpirun_command(case.cfd_ranks, [str(paths.executable("pcddFoam")), "-case", str(run_dir / "cfd"),
                                              "-couple", address, "-couplingTimeout", repr(case.timeout),
                                              "-couplingSchedule", case.coupling_schedule]
                             + (["-parallel"] if case.cfd_ranks > 1 else []))
    dem_cmd = mpirun_command(case.dem_ranks, [str(paths.executable("liggghts-pcdd")), "-in", "in.liggghts",
                                              "-log", "log.liggghts", "-screen", "none"])
    with open(cfd_log, "w") as cfd_out, open(run_dir / "dem" / "screen.txt", "w") as dem_out:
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
        interrupted = False
        disk_full = ""
        reserve = disk_space.reserve_bytes(case)
        # Room kept for the summary and the last ParaView files, freed if the
        # disk fills (other programs may fill it faster than we look).
        held = disk_space.Held(run_dir / ".disk_reserve")
        if threading.current_thread() is threading.main_thread():
            previous = {sig: signal.signal(sig, _raise_stopped) for sig in (signal.SIGTERM, signal.SIGINT)}
        try:
            while any(c is None for c in codes.values()):
                for side, proc in procs.items():
                    if codes[side] is None and proc.poll() is not None:
                        codes[side] = proc.returncode
                        if proc.returncode != 0 and first_failure is None:
                            first_failure = time.monotonic()
                            echo(f"\n{side} exited with status {proc.returncode}; waiting up to "
                                 f"{case.timeout + 5:.0f} s for the other side to stop")
                if first_failure is not None and time.monotonic() - first_failure > case.timeout + 5:
                    for side, proc in procs.items():
                        if codes[side] is None:
                            echo(f"{side} did not stop: killed")
                            _kill_group(proc)
                            codes[side] = proc.returncode if proc.returncode is not None else -9
                now = time.monotonic()
                if now - last_echo > (1.0 if tty else 10.0):
                    line = _progress(case, dem_log, started)
                    echo(("\r" + line) if tty else line, **({"end": "", "flush": True} if tty else {}))
                    last_echo = now
                free = disk_space.free_bytes(run_dir)  # statvfs: cheap at every look
                if free < reserve:
                    raise DiskFull(f"{free / disk_space.MB:.1f} MB free in {run_dir}, below the "
                                   f"{reserve / disk_space.MB:.1f} MB reserve")
                if now - last_vtk > 5.0:
                    try:
                        _convert_outputs(run_dir, case, echo)  # ParaView files while the run goes
                        checkpoints.write_manifests(run_dir, case, settled_only=True)
                    except OSError as e:
                        raise DiskFull(f"writing the ParaView files or a checkpoint manifest failed: {e}") from None
                    last_vtk = time.monotonic()
                time.sleep(0.2)
        except (KeyboardInterrupt, Stopped) as why:
            interrupted = True
            for proc in procs.values():
                _kill_group(proc)
            codes = {side: proc.returncode for side, proc in procs.items()}
            echo(f"\ninterrupted ({why or 'SIGINT'}): both codes stopped")
        except DiskFull as why:
            disk_full = str(why)
            for proc in procs.values():
                _kill_group(proc)
            codes = {side: proc.returncode for side, proc in procs.items()}
            echo(f"\nstopped: {disk_full}; both codes stopped, what they wrote is kept")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            for proc in procs.values():
                if proc.poll() is None:
                    _kill_group(proc)
    if address.startswith("unix:") and Path(address[5:]).exists():
        Path(address[5:]).unlink()
    wall = time.monotonic() - started
    dem_info = parse_dem_log(dem_log.read_text(errors="replace")) if dem_log.exists() else {}
    cfd_text = cfd_log.read_text(errors="replace")
    cfd_exec = re.findall(r"ExecutionTime = (\S+) s", cfd_text)
    exchange_cfd = re.search(r"demLink: (\d+) exchanges, (\S+) s receiving and sending, of which (\S+) s "
                             r"interpolating", cfd_text)
    ok = codes["dem"] == 0 and codes["cfd"] == 0
    summary = {
        "status": "complete" if ok else ("interrupted" if interrupted else "failed"),
        "case": case.name,
        "exit_status": codes,
        "inputs": asdict(case),
        "lambda": dem_info.get("lambda"),
        "final": {k: dem_info.get(k) for k in ("step", "time", "particles", "removed", "fed", "waiting", "mean_vy",
                                               "last_G_s", "exchanges")},
        "timings_s": {
            "wall": wall,
            "dem_loop": dem_info.get("dem_loop_s"),
            "dem_waiting_for_cfd": dem_info.get("exchange_wait_s"),
            "dem_packing": dem_info.get("exchange_pack_s"),
            "cfd_execution": float(cfd_exec[-1]) if cfd_exec else None,
            "cfd_exchange_io": float(exchange_cfd.group(2)) if exchange_cfd else None,
            "cfd_interpolation": float(exchange_cfd.group(3)) if exchange_cfd else None,
            "phases": parse_phases(dem_log.read_text(errors="replace") if dem_log.exists() else "", cfd_text),
        },
        "logs": {"dem": str(dem_log), "cfd": str(cfd_log)},
    }
    if not ok:
        summary["messages"] = ([f"disk: {disk_full}"] if disk_full else []) + _error_lines(
            dem_log, run_dir / "dem" / "screen.txt", cfd_log)
    held.release()
    if ok:
        checkpoints.write_manifests(run_dir, case, settled_only=False)
    newest, _ = checkpoints.newest_complete(run_dir)
    summary["newest_checkpoint"] = newest and {k: newest[k] for k in ("dem_step", "cfd_time")}
    write_text(run_dir / "summary.json", json.dumps(summary, indent=1) + "\n")  # never half a summary
    _convert_outputs(run_dir, case, echo)  # the last snapshots, now complete
    echo(f"\n{summary['status']}: DEM exit {codes['dem']}, CFD exit {codes['cfd']}; {run_dir / 'summary.json'}")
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
