"""The liggfoam command is scriptable: every subcommand has --help (exit 0),
bad input exits 2 with one clear line on stderr naming the problem, and
nothing is written for it."""

from __future__ import annotations

import subprocess

import pytest

from liggfoam.base import paths

LIGGFOAM = str(paths.ROOT / ".venv" / "bin" / "liggfoam")
SUBCOMMANDS = ["gas-case", "run", "post", "report", "compare", "verify", "batch", "vectors", "bench", "paths"]


def _call(*args):
    return subprocess.run([LIGGFOAM, *args], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_every_subcommand_has_help(sub):
    result = _call(sub, "--help")
    assert result.returncode == 0
    assert result.stdout.startswith(f"usage: liggfoam {sub}")


@pytest.mark.parametrize("args, message", [
    (["post", "/nonexistent/run"], "not a liggfoam run folder"),
    (["report", "/nonexistent/run"], "not a liggfoam run folder"),
    (["run", "/nonexistent/case"], "no such case file"),
    (["run", str(paths.CASES / "smoke"), "--set", "hamaker=strong"], "hamaker: 'strong' is not a number"),
    (["run", str(paths.CASES / "smoke"), "--set", "inlet_velocty=2"], "inlet_velocty: unknown key"),
    (["run", str(paths.CASES / "smoke"), "--set", "wall_forces=maybe"], "wall_forces: 'maybe' is not true or false"),
    (["batch", "/nonexistent/sweep.toml"], "no such sweep file"),
    (["verify", "settling", "/nonexistent/run"], "not a liggfoam run folder"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, args, message):
    result = _call(*args)
    assert result.returncode == 2, result.stdout + result.stderr
    assert message in result.stderr
    assert result.stderr.startswith("liggfoam: error:")


@pytest.mark.parametrize("args, message", [
    (["batch", str(paths.ROOT / "scripts" / "examples" / "sweep_u0_hamaker.toml"), "--parallel", "0"],
     "argument --parallel: must be a whole number >= 1, got 0"),
    (["bench", "--repeats", "two"], "argument --repeats: must be a whole number, got 'two'"),
    (["bench", "--scaling-steps", "-8"], "argument --scaling-steps: must be a whole number >= 0, got -8"),
    (["run", str(paths.CASES / "smoke"), "--dem-ranks", "0"], "argument --dem-ranks: must be a whole number >= 1"),
    (["run", str(paths.CASES / "smoke"), "--end-time", "soon"], "argument --end-time: invalid float value"),
    (["run", str(paths.CASES / "smoke"), "--set", "coupling_schedule=async"], "coupling_schedule: must be one of"),
])
def test_bad_arguments_exit_2_before_anything_runs(tmp_path, args, message):
    # (the sweep's runs would start in runs/: nothing may have started)
    result = _call(*args)
    assert result.returncode == 2, result.stdout + result.stderr
    assert message in result.stderr
    assert not (paths.ROOT / "runs" / "sweep_u0_hamaker").exists()


def test_a_run_folder_that_holds_a_run_is_kept(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "inputs.json").write_text("{}")
    result = _call("run", str(paths.CASES / "smoke"), "--out", str(out))
    assert result.returncode == 2 and "--force" in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["inputs.json"]
    assert (out / "inputs.json").read_text() == "{}"


def test_if_needed_skips_a_complete_run_and_sets_other_runs_aside(tmp_path):
    out = tmp_path / "run"
    smoke = str(paths.CASES / "smoke")
    first = _call("run", smoke, "--out", str(out), "--if-needed", "--set", "end_time=2e-4")
    assert first.returncode == 0, first.stdout + first.stderr
    again = _call("run", smoke, "--out", str(out), "--if-needed", "--set", "end_time=2e-4")
    assert again.returncode == 0 and "complete run of these inputs, skipped" in again.stdout
    other = _call("run", smoke, "--out", str(out), "--if-needed", "--set", "end_time=4e-4")
    assert other.returncode == 0, other.stdout + other.stderr
    assert "a run of other inputs, kept as" in other.stdout
    kept = tmp_path / "run.other-inputs-1"
    assert '"end_time": 0.0002' in (kept / "inputs.json").read_text()
    assert '"end_time": 0.0004' in (out / "inputs.json").read_text()


def test_set_takes_true_and_false_for_a_switch():
    from liggfoam.inputs.case import RunCase
    from liggfoam.cli import parse_assignments as _parse_assignments
    assert _parse_assignments(["wall_forces=true", "inlet_vdw=False"], RunCase) == {"wall_forces": True,
                                                                                  "inlet_vdw": False}


def test_srun_outside_a_slurm_job_is_refused_before_anything_is_written(tmp_path):
    import os
    env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
    result = subprocess.run([LIGGFOAM, "run", str(paths.CASES / "smoke"), "--out", str(tmp_path / "run"), "--set",
                             "mpi_launcher=srun"], capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "mpi_launcher: srun starts the codes inside a Slurm job" in result.stderr
    assert not (tmp_path / "run").exists()
    result = subprocess.run([LIGGFOAM, "run", str(paths.CASES / "smoke"), "--out", str(tmp_path / "run"), "--set",
                             "mpi_launcher=openmpi"], capture_output=True, text=True, timeout=120, env=env)
    assert result.returncode == 2 and "mpi_launcher: must be one of mpirun, mpiexec, srun" in result.stderr


def _on_a_terminal(command: list[str], columns: int, timeout: float = 300) -> tuple[int, str]:
    """Run ``command`` with a pseudo-terminal of ``columns`` columns as its
    stdin, stdout and stderr; its exit status and everything it wrote."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import termios
    import time
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    proc = subprocess.Popen(command, stdin=slave, stdout=slave, stderr=slave, close_fds=True, env=env)
    os.close(slave)
    out, deadline = b"", time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the other end closed
                break
            if not chunk:
                break
            out += chunk
        elif proc.poll() is not None:
            break
    os.close(master)
    return proc.wait(timeout=30), out.decode(errors="replace")


def test_a_terminal_gets_a_progress_bar_that_fits_its_width(tmp_path):
    """On a terminal (a pseudo-terminal 64 columns wide) `liggfoam run` draws
    a bar over the simulated time, with DEM steps/s and the ETA as h:mm:ss,
    every redraw within the width, ending at 100 %."""
    import re
    code, text = _on_a_terminal([LIGGFOAM, "run", str(paths.CASES / "smoke"), "--out", str(tmp_path / "run"),
                                 "--set", "end_time=4e-3"], columns=64)
    assert code == 0, text
    draws = [d for d in re.split(r"[\r\n]+", text) if "|" in d and "t = " in d]
    assert len(draws) >= 2, text
    assert all(len(d.rstrip()) <= 64 for d in draws), [d for d in draws if len(d.rstrip()) > 64]
    assert any(re.search(r"\d+ DEM steps/s, ETA \d+:\d\d:\d\d", d) for d in draws), draws
    assert draws[-1].lstrip().startswith("100%") and "t = 0.004/0.004 s" in draws[-1], draws[-1]
    assert "complete: DEM exit 0, CFD exit 0" in text
