"""Benchmarks: cost of the parts of a run, as ratios on the same machine.

``dem_step_costs`` times the DEM side on case 1's initial state (8230
particles at random in the riser, physics.md 2): stock LIGGGHTS with contacts
only, liggghts-pcdd with the same input, then with van der Waals, then with
PCDD drag in a frozen uniform gas. Each variant runs ``repeats`` times and
reports the median time per step (LIGGGHTS's own loop time, so start-up and
particle creation are not counted).
"""

from __future__ import annotations

import re
import statistics
import tempfile
from dataclasses import dataclass
from pathlib import Path

from ..base import paths
from ..models import kernels
from ..inputs.case import RunCase
from ..inputs.dem_input import drag_fix
from ..inputs.liggghts_pieces import Material, create_particles, header, pseudo_2d, walls
from ..base.mpi import run_mpi

D, L, N_CASE1, HAMAKER = 2.5e-3, 40e-3, 8230, 1.0e-20


@dataclass
class Timing:
    name: str
    seconds_per_step: float
    runs: list[float]


def dem_input(vdw: bool, drag: bool, steps: int, material: Material, *, n: int = N_CASE1,
              height: float = L, ranks: int = 1, state=None) -> str:
    """LIGGGHTS input: n particles at random in a D x height riser (case 1's
    solid fraction for n = 8230 N / 8230 and height = L n / 8230), or those
    of ``state`` (x, y, v_x, v_y: a riser in full flow, full_flow.py)."""
    if state is None:
        x, y = kernels.random_packing(n, D, height, material.diameter, seed=1)
        moving = ""
    else:
        x, y, vx, vy = state
        # create_atoms numbers the particles 1, 2, ... in this order
        moving = "".join(f"set             atom {k} vx {float(u)!r} vy {float(v)!r}\n"
                         for k, (u, v) in enumerate(zip(vx, vy), start=1))
    if vdw:
        pair = ("pair_style      hybrid/overlay gran model hooke/stiffness tangential history "
                f"vdw/hamaker {HAMAKER!r} h0 {kernels.H0!r}\npair_coeff      * * gran\n"
                f"pair_coeff      * * vdw/hamaker\nfix             wallvdw all wall/vdw {HAMAKER!r} h0 {kernels.H0!r}\n")
    else:
        pair = "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
    reach = 3 * 2.5 * material.diameter if ranks > 1 else None  # fix pcdd/drag's 3h
    pair_reach = material.diameter * (1.5 if vdw else 1.0)  # vdw/hamaker's default cut-off gap: d_p / 2
    return (header(D, height, material, ghost_reach=reach, pair_reach=pair_reach) + pair + walls(D, height, material)
            + "timestep        2.5e-7\n"
            + create_particles(x, y, material) + moving
            # the drag of a run with the default keys, in a uniform gas
            + (drag_fix(RunCase()) + " gas uniform 0.0 1.7 0.0 0.0\n" if drag else "")
            + "fix             gravity all gravity 9.81 vector 0.0 -1.0 0.0\n"
            + "fix             integrate all nve/sphere\n" + pseudo_2d()
            + f"thermo          {steps}\nrun             {steps}\n")


def loop_time(log_text: str) -> tuple[float, int]:
    match = re.search(r"Loop time of (\S+) on \d+ procs for (\d+) steps", log_text)
    if not match:
        raise RuntimeError("no 'Loop time' line in the LIGGGHTS output:\n" + log_text[-1500:])
    return float(match.group(1)), int(match.group(2))


def dem_step_costs(steps: int = 2000, repeats: int = 3) -> list[Timing]:
    material = Material()
    variants = [
        ("stock liggghts, contacts", "/usr/bin/liggghts", False, False),
        ("liggghts-pcdd, contacts", str(paths.executable("liggghts-pcdd")), False, False),
        ("liggghts-pcdd, contacts + vdW", str(paths.executable("liggghts-pcdd")), True, False),
        ("liggghts-pcdd, contacts + vdW + PCDD drag", str(paths.executable("liggghts-pcdd")), True, True),
    ]
    timings = {name: [] for name, *_ in variants}
    with tempfile.TemporaryDirectory(prefix="liggfoam-bench-") as tmp:
        folder = Path(tmp)
        scripts = {}
        for name, _exe, vdw, drag in variants:
            path = folder / f"bench_{len(scripts)}.in"
            path.write_text(dem_input(vdw, drag, steps, material))
            scripts[name] = path
        # Interleave the repeats so that a noisy phase of the machine hits all variants.
        for _ in range(repeats):
            for name, exe, _vdw, _drag in variants:
                log = folder / "run.log"
                code = run_mpi(1, [exe, "-in", scripts[name].name, "-log", "none"], cwd=folder, log=log)
                text = log.read_text(errors="replace")
                if code != 0:
                    raise RuntimeError(f"{name} failed:\n{text[-1500:]}")
                seconds, nsteps = loop_time(text)
                timings[name].append(seconds / nsteps)
    return [Timing(name, statistics.median(runs), runs) for name, runs in timings.items()]


def format_timings(timings: list[Timing]) -> str:
    base = timings[0].seconds_per_step
    lines = [f"{'variant':<44} {'ms/step':>9} {'vs stock':>9}"]
    for t in timings:
        lines.append(f"{t.name:<44} {1e3 * t.seconds_per_step:9.3f} {t.seconds_per_step / base:9.2f}")
    return "\n".join(lines)
