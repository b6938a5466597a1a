"""The bench's second state: case 1's riser in full flow.

The initial state (particles at random, at rest, in a still gas) costs the
DEM less than a riser in full flow does (a dense bottom region, particles at
gas speed, more neighbour-list builds): the toolkit's full case 1 ran at
about two thirds of the initial state's speed. The bench therefore makes a
full-flow state itself: case 1 with default inputs (overlapped) run to
STATE_TIME with a checkpoint at its end, kept in BENCH_DIR/full_flow_state
and made again only when its inputs change (about 2 minutes on two cores;
the folder holds about 40 MB, not committed). From it:

  - stock LIGGGHTS and liggghts-pcdd alone start from the state's particles
    (the last snapshot's places and velocities, written into the same
    LIGGGHTS input for both: the same state side by side);
  - pcddFoam alone replays those particles;
  - the coupled runs (lockstep and overlapped) are branches of the state
    run at its checkpoint (liggfoam branch): particles, gas and the feed's
    state as the run left them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..base import paths
from ..inputs.case import RunCase, load_case
from ..runs import run_outputs
from ..runs.branch import branch
from ..runs.code_logs import parse_dem_log, parse_phases
from ..runs.resume import run_if_needed

#: The state's simulated time [s]: G_s's 10 ms windows of case 1's riser are
#: flat from about 0.02 s (the validation record), so at 0.05 s the riser
#: has been through twice.
STATE_TIME = 0.05
STATE_FOLDER = "full_flow_state"


def state_case(state_time: float = STATE_TIME) -> RunCase:
    """Case 1's inputs run to ``state_time`` (a whole number of exchanges),
    with one checkpoint and one snapshot at its end and no other outputs."""
    case = load_case(paths.CASES / "case1")
    exchanges = max(1, round(state_time / case.cfd_dt))
    end = exchanges * case.cfd_dt
    return replace(case, name="bench_full_flow", end_time=end, coupling_schedule="overlapped",
                   checkpoint_every=end, dump_every=exchanges * case.interval,
                   thermo_every=exchanges * case.interval, probe_every=0, cfd_write_every=10**9)


def make_state(bench_dir: Path, state_time: float = STATE_TIME, echo=print) -> Path:
    """The state run's folder (run unless a complete run of these inputs is there)."""
    folder = Path(bench_dir) / STATE_FOLDER
    case = state_case(state_time)
    summary = run_if_needed(case, folder, echo=lambda *a, **k: None)
    if summary is not None:
        if summary["status"] != "complete":
            raise RuntimeError(f"the full-flow state run failed: {summary.get('messages')}")
        echo(f"full-flow state: case 1 to t = {case.end_time:g} s in {summary['timings_s']['wall']:.0f} s "
             f"({folder})")
    return folder


def state_particles(state_dir: Path) -> run_outputs.Particles:
    """The particles at the state's end (its last snapshot)."""
    case = run_outputs.load_inputs(state_dir)
    step, path = run_outputs.complete_snapshots(state_dir)[-1]
    if step != case.dem_steps:
        raise RuntimeError(f"{state_dir}: the last snapshot is of step {step}, not the run's end {case.dem_steps}")
    return run_outputs.read_particles(path, case.dem_dt)


def particle_places(particles: run_outputs.Particles) -> tuple[np.ndarray, ...]:
    """x, y, v_x, v_y of the state's particles (in the order of their ids)."""
    return tuple(np.asarray(particles[name], dtype=float) for name in ("x", "y", "vx", "vy"))


def coupled_from_state(state_dir: Path, out: Path, dem_steps: int, schedule: str) -> dict:
    """A branch of the state run at its end for ``dem_steps`` more DEM steps
    on ``schedule``, outputs off; its summary."""
    case = run_outputs.load_inputs(state_dir)
    end = case.end_time + dem_steps * case.dem_dt
    overrides = {"end_time": end, "coupling_schedule": schedule, "checkpoint_every": 0.0, "dump_every": 0,
                 "thermo_every": dem_steps}
    summary = branch(state_dir, case.end_time, out, overrides, force=True, echo=lambda *a, **k: None)
    if summary["status"] != "complete":
        raise RuntimeError(f"coupled run from the full-flow state failed: {summary.get('messages')}")
    return {**summary, "timings_s": own_leg_timings(Path(out), summary["timings_s"])}


def own_leg_timings(run_dir: Path, timings: dict) -> dict:
    """A branch's timings of its own leg: the DEM log holds the parent's legs
    before it (a summary sums them all), so its loop time and phases are
    read from after the log's last read_restart; the thermo columns
    (waiting, packing) and pcddFoam's last timing line are the leg's own."""
    text = (run_dir / "dem" / "log.liggghts").read_text(errors="replace")
    leg = text[text.rindex("\nread_restart "):]
    cfd_text = (run_dir / "cfd" / "log.pcddFoam").read_text(errors="replace")
    return {**timings, "dem_loop": parse_dem_log(leg)["dem_loop_s"], "phases": parse_phases(leg, cfd_text)}
