"""Running a coupled case: both codes under mpirun joined by a socket, the
watch over them while they run (progress, exits, stop requests, the disk),
and summary.json.

The CFD side listens on a Unix socket and the DEM side connects. If either
code exits non-zero, the other gets timeout + 5 s to notice (it does,
through the socket) before it is killed; summary.json says "status":
"failed" and both exit codes. SIGTERM or SIGINT asks for a clean stop at
the next exchange, with a checkpoint; a second one kills both. The run
folder's layout is in run_folder.py.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict
from pathlib import Path

from ..base import paths
from ..base.atomic_files import write_text
from . import checkpoints, disk_space, time_series, vtk_output
from ..inputs.case import RunCase
from .code_logs import error_lines, parse_dem_log, parse_phases, progress_line, progress_state
from ..inputs.dem_input import STOP_FILE
from ..base.mpi import LAUNCHERS, mpi_env, mpirun_command, require_launcher
from .run_folder import prepare_run, resume_history, run_lock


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
    require_launcher(case.mpi_launcher)  # a resumed or branched run's too
    if locked:
        return _CoupledRun(case, run_dir, resume_from, echo).carry_out()
    with run_lock(run_dir):
        return _CoupledRun(case, run_dir, resume_from, echo).carry_out()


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



class _CoupledRun:
    """One pass of both codes over a prepared run folder, start to summary."""

    def __init__(self, case: RunCase, run_dir: Path, resume_from: dict | None, echo):
        self.case, self.run_dir, self.resume_from, self.echo = case, run_dir, resume_from, echo
        self.address = _socket_address(run_dir)
        self.stop_file = run_dir / STOP_FILE
        self.cfd_log = run_dir / "cfd" / "log.pcddFoam"
        self.dem_log = run_dir / "dem" / "log.liggghts"
        self.procs: dict[str, subprocess.Popen] = {}
        self.codes: dict[str, int | None] = {"dem": None, "cfd": None}
        self.first_failure = None   # when the first code exited non-zero
        self.stop_reason = ""       # why a clean stop was asked for
        self.stopping_on_signal = False  # then a second signal kills both codes
        self.stop_deadline = None
        self.killed = ""            # why both codes were killed
        self.last_echo = self.last_vtk = 0.0
        # a bar on a terminal (for the command's own printing only: a caller's
        # echo gets the plain lines)
        self.tty = sys.stdout.isatty() and (echo is print or getattr(echo, "prints_to_stdout", False))
        self.bar = None
        self.reserve = disk_space.reserve_bytes(case)
        self.held = None
        self.series = None  # the series file's writer (dump_format "hdf5")

    def carry_out(self) -> dict:
        self.stop_file.unlink(missing_ok=True)  # a request already honoured
        self._write_dem_input()
        self._announce()
        self.started = time.monotonic()
        mode = "a" if self.resume_from else "w"  # a resumed run appends to the logs
        if self.case.dump_format == "hdf5":
            self.series = time_series.SeriesWriter(time_series.series_path(self.run_dir), self.case)
        try:
            return self._carry_out(mode)
        finally:
            if self.series is not None:
                self.series.close()

    def _carry_out(self, mode: str) -> dict:
        with open(self.cfd_log, mode) as cfd_out, open(self.run_dir / "dem" / "screen.txt", mode) as dem_out:
            self._start_codes(cfd_out, dem_out)
            # Room kept for the summary, the stop's checkpoint and the last
            # ParaView files, freed if the disk fills (other programs may
            # fill it faster than we look).
            self.held = disk_space.DiskReserve(self.run_dir / ".disk_reserve", disk_space.held_bytes(self.case))
            try:
                self._watch()
            finally:
                if self.bar is not None:
                    self.bar.show(progress_state(self.case, self.dem_log, self.started,
                                                 self.resume_from["dem_step"] if self.resume_from else 0))
                    self.bar.close()
                    self.echo, self.bar = print, None
        self.stop_file.unlink(missing_ok=True)
        if self.address.startswith("unix:") and Path(self.address[5:]).exists():
            Path(self.address[5:]).unlink()
        return self._finish(time.monotonic() - self.started)

    # -- start -------------------------------------------------------------

    def _write_dem_input(self) -> None:
        case, resume_from = self.case, self.resume_from
        text = (case.liggghts_input(self.address) if resume_from is None else
                case.resumed_liggghts_input(self.address, f"checkpoints/dem.{resume_from['dem_step']}.restart"))
        (self.run_dir / "dem" / "in.liggghts").write_text(text)

    def _announce(self) -> None:
        case, resume_from = self.case, self.resume_from
        self.echo(f"run folder {self.run_dir}; {case.dem_ranks} DEM rank(s), {case.cfd_ranks} CFD rank(s), "
                  f"each started by {LAUNCHERS[case.mpi_launcher].meaning}"
                  + (f"; resumed from the checkpoint of DEM step {resume_from['dem_step']} "
                     f"(t = {resume_from['cfd_time']} s)" if resume_from else ""))
        output = disk_space.expected_output(case)
        self.echo(f"expected output {output['total'] / disk_space.MB:.1f} MB ({disk_space.describe(output)}); "
                  f"{disk_space.free_bytes(self.run_dir) / disk_space.MB:.0f} MB free")

    def _start_codes(self, cfd_out, dem_out) -> None:
        case, run_dir = self.case, self.run_dir
        env = paths.openfoam_env(mpi_env())
        cfd_cmd = mpirun_command(case.cfd_ranks, [str(paths.executable("pcddFoam")), "-case", str(run_dir / "cfd"),
                                                  "-couple", self.address, "-couplingTimeout", repr(case.timeout),
                                                  "-couplingSchedule", case.coupling_schedule]
                                 + (["-parallel"] if case.cfd_ranks > 1 else []), case.mpi_launcher)
        # A resumed run appends to the log (its input's first line opens it).
        dem_cmd = mpirun_command(case.dem_ranks, [str(paths.executable("liggghts-pcdd")), "-in", "in.liggghts",
                                                  "-log", "none" if self.resume_from else "log.liggghts",
                                                  "-screen", "none"], case.mpi_launcher)
        self.procs["cfd"] = subprocess.Popen(cfd_cmd, stdin=subprocess.DEVNULL, stdout=cfd_out,
                                             stderr=subprocess.STDOUT, env=env, start_new_session=True,
                                             preexec_fn=die_with_parent)
        self.procs["dem"] = subprocess.Popen(dem_cmd, cwd=run_dir / "dem", stdin=subprocess.DEVNULL,
                                             stdout=dem_out, stderr=subprocess.STDOUT, env=env,
                                             start_new_session=True, preexec_fn=die_with_parent)

    # -- watch -------------------------------------------------------------

    def _watch(self) -> None:
        """Until both codes have exited: look every 0.2 s; a signal asks for a
        clean stop, a second one kills both."""
        previous = {}
        if threading.current_thread() is threading.main_thread():
            previous = {sig: signal.signal(sig, _raise_stopped) for sig in (signal.SIGTERM, signal.SIGINT)}
        try:
            while any(code is None for code in self.codes.values()):
                try:
                    self._look()
                    time.sleep(0.2)
                except (KeyboardInterrupt, Stopped) as why:
                    if self.stopping_on_signal:
                        self.killed = f"{why or 'SIGINT'} while stopping"
                        break
                    self._ask_to_stop(str(why) or "SIGINT")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            for proc in self.procs.values():
                if proc.poll() is None:
                    _kill_group(proc)
            self.codes = {side: proc.returncode for side, proc in self.procs.items()}
            if self.killed:
                self.echo(f"\n{self.killed}: both codes killed")

    def _look(self) -> None:
        self._note_exits()
        now = time.monotonic()
        if self._past_deadline(now):
            self._kill_the_rest()
            return
        if now - self.last_echo > (1.0 if self.tty else 10.0):
            start_step = self.resume_from["dem_step"] if self.resume_from else 0
            if self.tty:
                if self.bar is None:
                    from .progress import TerminalBar
                    self.bar = TerminalBar(self.case.end_time, start_step * self.case.dem_dt)
                    self.echo = self.bar.say
                self.bar.show(progress_state(self.case, self.dem_log, self.started, start_step))
            else:
                self.echo(progress_line(self.case, self.dem_log, self.started, start_step))
            self.last_echo = now
        free = disk_space.free_bytes(self.run_dir)  # statvfs: cheap at every look
        if free < self.reserve and not self.stop_reason:
            self._ask_to_stop(f"disk: {free / disk_space.MB:.1f} MB free in {self.run_dir}, below the "
                              f"{self.reserve / disk_space.MB:.1f} MB reserve", disk=True)
        if now - self.last_vtk > 5.0 and not self.stop_reason:
            try:
                _convert_outputs(self.run_dir, self.case, self.echo, self.series)  # ParaView files as the run goes
                checkpoints.write_manifests(self.run_dir, self.case, settled_only=True)
            except OSError as e:
                self._ask_to_stop(f"disk: writing the ParaView files or a checkpoint manifest failed: {e}",
                                  disk=True)
            self.last_vtk = time.monotonic()

    def _note_exits(self) -> None:
        for side, proc in self.procs.items():
            if self.codes[side] is None and proc.poll() is not None:
                self.codes[side] = proc.returncode
                if proc.returncode != 0 and self.first_failure is None:
                    self.first_failure = time.monotonic()
                    self.echo(f"\n{side} exited with status {proc.returncode}; waiting up to "
                              f"{self.case.timeout + 5:.0f} s for the other side to stop")

    def _past_deadline(self, now: float) -> bool:
        """The other code had its time to notice a failure, or a clean stop
        took longer than an exchange may."""
        return ((self.first_failure is not None and now - self.first_failure > self.case.timeout + 5)
                or (self.stop_deadline is not None and now > self.stop_deadline))

    def _kill_the_rest(self) -> None:
        for side, proc in self.procs.items():
            if self.codes[side] is None:
                self.echo(f"{side} did not stop: killed")
                _kill_group(proc)
                self.codes[side] = proc.returncode if proc.returncode is not None else -9

    def _ask_to_stop(self, reason: str, *, disk: bool = False) -> None:
        # disk: the held file's room is for the stop's checkpoint
        if disk:
            self.held.release()
        self.stop_reason, self.stopping_on_signal = reason, not disk
        self.stop_file.touch()
        self.stop_deadline = time.monotonic() + self.case.timeout + 30
        self.echo(f"\n{reason}: stopping at the next exchange with a checkpoint"
                  + (" (again to stop at once)" if self.stopping_on_signal else ""))

    # -- finish ------------------------------------------------------------

    def _finish(self, wall: float) -> dict:
        """summary.json, the checkpoints' manifests, the last ParaView files."""
        run_dir, case, codes = self.run_dir, self.case, self.codes
        dem_text = self.dem_log.read_text(errors="replace") if self.dem_log.exists() else ""
        dem_info = parse_dem_log(dem_text)
        cfd_text = self.cfd_log.read_text(errors="replace")
        ok = codes["dem"] == 0 and codes["cfd"] == 0
        stopped = ok and dem_info.get("step") != case.dem_steps
        status = ("stopped" if stopped else "complete") if ok else ("interrupted" if self.killed else "failed")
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
            "timings_s": _timings(wall, dem_info, dem_text, cfd_text),
            # relative to the run folder: it may be moved or published
            "logs": {"dem": str(self.dem_log.relative_to(run_dir)), "cfd": str(self.cfd_log.relative_to(run_dir))},
        }
        if self.stop_reason:
            summary["stop_reason"] = self.stop_reason
        if not ok or stopped:
            summary["messages"] = ([self.stop_reason] if self.stop_reason else []) + error_lines(
                self.dem_log, run_dir / "dem" / "screen.txt", self.cfd_log)
        self.held.release()
        checkpoints.write_manifests(run_dir, case, settled_only=not ok, ended=True)
        newest, _ = checkpoints.newest_complete(run_dir)
        summary["newest_checkpoint"] = newest and {k: newest[k] for k in ("dem_step", "cfd_time")}
        summary["resumed"] = resume_history(run_dir)
        if (run_dir / "branch.json").is_file():  # a branch names its parent (runs/branch.py)
            summary["parent"] = json.loads((run_dir / "branch.json").read_text())
        if status != "complete" and newest:
            summary["resume_with"] = f"liggfoam run --resume {run_dir}"
        write_text(run_dir / "summary.json", json.dumps(summary, indent=1) + "\n", durable=True)  # never half a summary
        _convert_outputs(run_dir, case, self.echo, self.series, finished=True)  # the last snapshots, now complete
        self.echo(f"\n{summary['status']}: DEM exit {codes['dem']}, CFD exit {codes['cfd']}; "
                  f"{run_dir / 'summary.json'}"
                  + (f"\ncontinue with: {summary['resume_with']}" if "resume_with" in summary else ""))
        return summary


def _timings(wall: float, dem_info: dict, dem_text: str, cfd_text: str) -> dict:
    cfd_exec = re.findall(r"ExecutionTime = (\S+) s", cfd_text)
    exchange_cfd = re.findall(r"demLink: (\d+) exchanges, (\S+) s receiving and sending, of which (\S+) s "
                              r"interpolating", cfd_text)
    exchange_cfd = exchange_cfd[-1] if exchange_cfd else None
    return {
        "wall": wall,
        "dem_loop": dem_info.get("dem_loop_s"),
        "dem_waiting_for_cfd": dem_info.get("exchange_wait_s"),
        "dem_packing": dem_info.get("exchange_pack_s"),
        "cfd_execution": float(cfd_exec[-1]) if cfd_exec else None,
        "cfd_exchange_io": float(exchange_cfd[1]) if exchange_cfd else None,
        "cfd_interpolation": float(exchange_cfd[2]) if exchange_cfd else None,
        "phases": parse_phases(dem_text, cfd_text),
    }


def _convert_outputs(run_dir: Path, case: RunCase, echo, series=None, finished: bool = False) -> None:
    """The series file's new records (dump_format "hdf5"), else the VTK files."""
    if series is not None:
        series.store_new(run_dir, finished=finished)  # an error here is the run's: its records are at stake
        return
    try:
        vtk_output.convert_new(run_dir, case)
    except (OSError, ValueError) as error:  # a VTK problem must not stop the run
        echo(f"\nVTK conversion: {error}")
