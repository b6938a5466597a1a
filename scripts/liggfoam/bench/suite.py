"""The side-by-side benchmark: on one machine, in one invocation,
the same simulated time of case 1's initial state (8230 particles at random
in the riser, u0 = 1.7 m/s) run by

  1. stock /usr/bin/liggghts, contacts only (the floor of the DEM part);
  2. liggghts-pcdd alone: contacts, van der Waals, PCDD drag in a frozen gas;
  3. pcddFoam alone replaying the initial particles (a frozen bed: PAF,
     source and gas solve every step; the moving bed of the coupled run
     costs its pressure solver more iterations, so (4) / (2) + (3) is an
     upper bound of the coupling's own cost);
  4. the coupled run (both over the socket, `liggfoam run`), lockstep;
  4b. the same on the overlapped schedule (the CFD step on the other core
     while the DEM advances, the gas one exchange behind);
  5. Debian's DPMFoam with a colliding cloud (liggfoam.bench.dpmfoam_case).

Each runs `repeats` times, interleaved, and the median of its time loop is
kept (start-up and set-up are not counted: LIGGGHTS's loop time, the sum of
pcddFoam's phases, the DEM loop of the coupled run, DPMFoam's execution
time after its first step). Results: BENCH_DIR/results.json and
BENCH_DIR/results.md.
"""

from __future__ import annotations

import json
import os
import re
import statistics
import tempfile
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from ..base import paths
from ..coupling import protocol
from ..inputs.case import RunCase, load_case
from ..runs import run_outputs
from ..runs.code_logs import parse_phases
from ..inputs.foam_case import gas_case_of, mesh_case, run_gas_solver, write_case
from ..runs.launch import run
from ..inputs.liggghts_pieces import Material
from ..base.mpi import run_mpi
from . import dpmfoam_case, full_flow
from .dem_steps import L as L_CASE1, N_CASE1, dem_input, loop_time


def bench_case(dem_steps: int) -> RunCase:
    """Case 1's inputs for `dem_steps` DEM steps, outputs off."""
    case = load_case(paths.CASES / "case1")
    return replace(case, name="bench", end_time=dem_steps * case.dem_dt, thermo_every=dem_steps,
                   dump_every=0, probe_every=0, cfd_write_every=10**9)


def _stock_and_pcdd_dem(folder: Path, steps: int, state=None) -> dict[str, float]:
    """(1) and (2): LIGGGHTS loop seconds, from the initial state or from
    ``state`` (the full-flow particles' x, y, v_x, v_y)."""
    material = Material()
    out = {}
    for name, exe, vdw, drag in (("stock_liggghts", "/usr/bin/liggghts", False, False),
                                 ("liggghts_pcdd", str(paths.executable("liggghts-pcdd")), True, True)):
        script = folder / f"{name}.in"
        script.write_text(dem_input(vdw, drag, steps, material, state=state))
        log = folder / f"{name}.log"
        if run_mpi(1, [exe, "-in", script.name, "-log", "none"], cwd=folder, log=log) != 0:
            raise RuntimeError(f"{name} failed:\n{log.read_text(errors='replace')[-1500:]}")
        seconds, _ = loop_time(log.read_text(errors="replace"))
        out[name] = seconds
    return out


def _pcddfoam_alone(folder: Path, case: RunCase, places=None) -> float:
    """(3): pcddFoam with the case's initial particles (or those at
    ``places``, x and y), its time loop (phases) in seconds."""
    gas = replace(gas_case_of(case), particle_source="file", cfd_write_every=10**9)
    case_dir = write_case(folder / "pcddfoam", gas, force=True)
    x, y = case.initial_packing() if places is None else places
    r = case.diameter / 2
    (case_dir / "constant" / "particles").write_text(
        "".join(f"{float(a)!r} {float(b)!r} {r!r} 0 0 0\n" for a, b in zip(x, y)))
    mesh_case(case_dir)
    text = run_gas_solver(case_dir).read_text()
    return sum(parse_phases("", text)["cfd"].values())


def _coupled(folder: Path, case: RunCase) -> dict:
    """(4): the coupled run; its DEM loop and summary."""
    summary = run(case, folder / f"coupled_{case.coupling_schedule}", force=True, echo=lambda *a, **k: None)
    if summary["status"] != "complete":
        raise RuntimeError(f"coupled run failed: {summary.get('messages')}")
    return summary


def _dpmfoam(folder: Path, case: RunCase) -> float:
    """(5): DPMFoam's execution time from its first step to its last."""
    case_dir = dpmfoam_case.write_dpm_case(folder / "dpmfoam", case, force=True)
    text = dpmfoam_case.run_dpmfoam(case_dir).read_text()
    times = [float(t) for t in re.findall(r"^ExecutionTime = (\S+) s", text, re.MULTILINE)]
    if len(times) < 2:
        raise RuntimeError("DPMFoam wrote fewer than two time steps")
    # The first step holds the injection of the whole bed: left out, and the
    # remaining steps scaled to the full count.
    return (times[-1] - times[0]) * len(times) / (len(times) - 1)


def scaling(folder: Path, *, steps: int = 800, counts=(2058, 8230, 32920), ranks=(1, 2),
            echo=print) -> dict:
    """liggghts-pcdd (contacts, vdW, PCDD drag, frozen gas) at several particle
    counts, the riser made taller at case 1's solid fraction, on 1 and 2 ranks:
    seconds per particle-step and the exponent of loop time ~ N^p (1 rank)."""
    material = Material()
    exe = str(paths.executable("liggghts-pcdd"))
    rows = []
    for n in counts:
        height = L_CASE1 * n / N_CASE1
        for np_ in ranks:
            script = folder / f"scale_{n}_{np_}.in"
            script.write_text(dem_input(True, True, steps, material, n=n, height=height, ranks=np_))
            log = folder / "scale.log"
            if run_mpi(np_, [exe, "-in", script.name, "-log", "none"], cwd=folder, log=log) != 0:
                raise RuntimeError(f"scaling run n={n} ranks={np_} failed:\n{log.read_text(errors='replace')[-1500:]}")
            seconds, _ = loop_time(log.read_text(errors="replace"))
            rows.append({"particles": n, "ranks": np_, "seconds": seconds,
                         "seconds_per_particle_step": seconds / (n * steps)})
            echo(f"scaling: {n} particles, {np_} rank(s): {seconds:.2f} s")
    one = [r for r in rows if r["ranks"] == 1]
    exponent = float(np.polyfit(np.log([r["particles"] for r in one]), np.log([r["seconds"] for r in one]), 1)[0])
    speedup = {str(n): next(r["seconds"] for r in rows if r["particles"] == n and r["ranks"] == 1)
               / next(r["seconds"] for r in rows if r["particles"] == n and r["ranks"] == max(ranks))
               for n in counts} if len(ranks) > 1 else {}
    return {"steps": steps, "rows": rows, "exponent_time_vs_particles": exponent,
            f"speedup_{max(ranks)}_ranks": speedup}


def exchange_bytes(n_particles: int, nx: int, ny: int) -> dict[str, int]:
    """Bytes of the two frames of one exchange (liggfoam.coupling.protocol, as sent)."""
    n = n_particles
    zeros = np.zeros
    dem = protocol.Frame(protocol.DEM_TO_CFD, 1, 0.0, n, [
        protocol.Field.ints("id", np.arange(n)), protocol.Field.reals("x", zeros(3 * n), 3),
        protocol.Field.reals("v", zeros(3 * n), 3), protocol.Field.reals("radius", zeros(n)),
        protocol.Field.reals("force", zeros(3 * n), 3)])
    cfd = protocol.Frame(protocol.CFD_TO_DEM, 1, 0.0, n, [
        protocol.Field.ints("id", np.arange(n)), protocol.Field.reals("u", zeros(3 * n), 3),
        protocol.Field.reals("gradp", zeros(3 * n), 3), protocol.Field.reals("eps_cell", zeros(n)),
        protocol.Field.reals("eps_field", zeros(nx * ny))])
    return {"dem_to_cfd": len(protocol.encode(dem)), "cfd_to_dem": len(protocol.encode(cfd))}


# The speed targets: (state, name, limit, at_most); met when the value is at
# most the limit (at_most) or at least it. Ratios of loop times over the
# same simulated time from the same state. The full-flow ones are the
# toolkit's own costs above the stock-LIGGGHTS floor of a riser as a run
# spends most of its time in; the initial-state ones stay for comparison
# with older results.
TARGETS = (
    ("full_flow", "liggghts_pcdd / stock_liggghts", 1.5, True),
    ("full_flow", "coupled_overlapped / liggghts_pcdd", 1.1, True),
    ("full_flow", "coupled_overlapped / stock_liggghts", 1.6, True),
    ("initial", "liggghts_pcdd / stock_liggghts", 2.2, True),
    ("initial", "pcddfoam / stock_liggghts", 0.5, True),
    ("initial", "coupled / (liggghts_pcdd + pcddfoam)", 1.3, True),
    ("initial", "coupled_overlapped / liggghts_pcdd", 1.1, True),
    ("initial", "scaling exponent of liggghts-pcdd (2k-32k particles)", 1.05, True),
    ("initial", "liggghts-pcdd speed-up on 2 ranks (8230 particles)", 1.8, False),
    ("initial", "exchange share of the coupled wall time", 0.02, True),
    ("initial", "coupled / dpmfoam", 1.0, True),
)
#: The states the variants start from, and what each is.
STATES = {"initial": "case 1's initial state: 8230 particles at random and at rest, the gas still",
          "full_flow": "case 1's riser in full flow (bench/full_flow.py)"}
#: The variants each state runs (DPMFoam: the initial state only).
VARIANTS = ("stock_liggghts", "liggghts_pcdd", "pcddfoam", "coupled", "coupled_overlapped", "dpmfoam")
CORES = {"stock_liggghts": 1, "liggghts_pcdd": 1, "pcddfoam": 1, "coupled": 2, "coupled_overlapped": 2,
         "dpmfoam": 1}


def dem_profile(timings: dict) -> dict[str, float]:
    """Where the coupled run's DEM loop goes, in seconds: LIGGGHTS's pair
    forces and neighbour lists, each of the toolkit's fixes, the coupling
    (packing, waiting for the CFD side) and, as the remainder of LIGGGHTS's
    "other", the stock fixes and the integration (nve/sphere, gravity, the
    pseudo-2D setforce, the granular side walls)."""
    dem = timings["phases"]["dem"]
    own = {k: v for k, v in dem.items() if not k.startswith("liggghts ")}
    profile = {"liggghts pair forces": dem.get("liggghts pair forces", 0.0),
               "liggghts neighbour lists": dem.get("liggghts neighbour lists", 0.0),
               **{f"fix {k}": v for k, v in own.items()},
               "coupling: packing and unpacking": timings["dem_packing"],
               "coupling: waiting for the CFD side": timings["dem_waiting_for_cfd"]}
    other = dem.get("liggghts other (integration and all fixes)", 0.0)
    profile["stock fixes and integration"] = max(
        other - sum(own.values()) - timings["dem_packing"] - timings["dem_waiting_for_cfd"], 0.0)
    return profile


def exchange_seconds(timings: dict) -> float:
    """The exchange's own cost in a lockstep run: the DEM side's packing and
    unpacking, plus the part of its wait that is not the CFD side's work
    (particles, gas solve, writing, the gas at the particles), i.e. the
    transfer and the CFD side's reading and sending."""
    cfd = timings["phases"]["cfd"]
    cfd_work = sum(cfd.get(k, 0.0) for k in ("particles", "gas solve", "writing", "gas at the particles"))
    return timings["dem_packing"] + max(timings["dem_waiting_for_cfd"] - cfd_work, 0.0)


def _one_repeat(folder: Path, case: RunCase, state_dir: Path, places, dem_steps: int, dpmfoam: bool,
                runs: dict, summaries: dict) -> None:
    """Every variant once from each state, their loop times appended to ``runs``
    (and the coupled runs' timings to ``summaries``), by state and variant."""
    for state, dem_state in (("initial", None), ("full_flow", places)):
        for name, seconds in _stock_and_pcdd_dem(folder, dem_steps, dem_state).items():
            runs[state][name].append(seconds)
    runs["initial"]["pcddfoam"].append(_pcddfoam_alone(folder, case))
    runs["full_flow"]["pcddfoam"].append(_pcddfoam_alone(folder, case, places[:2]))
    for name, schedule in (("coupled", "lockstep"), ("coupled_overlapped", "overlapped")):
        summary = _coupled(folder, replace(case, coupling_schedule=schedule))
        branched = full_flow.coupled_from_state(state_dir, folder / f"full_flow_{schedule}", dem_steps, schedule)
        for state, done in (("initial", summary), ("full_flow", branched)):
            summaries[state][name].append(done["timings_s"])
            runs[state][name].append(done["timings_s"]["dem_loop"])
    if dpmfoam:
        runs["initial"]["dpmfoam"].append(_dpmfoam(folder, case))


def state_results(runs: dict, summaries: dict, case: RunCase, dem_steps: int) -> dict:
    """One state's variants (median loop time, per simulated ms, per core),
    ratios, exchange, phases, DEM profile and the full case's projection."""
    sim_ms = dem_steps * case.dem_dt * 1e3
    median = {k: statistics.median(v) for k, v in runs.items() if v}
    n = case.n_particles
    variants = {name: {"seconds": t, "runs": runs[name], "wall_per_simulated_ms": t / sim_ms, "cores": CORES[name],
                       "particle_steps_per_second_per_core": n * dem_steps / (t * CORES[name])}
                for name, t in median.items()}

    def middle(name):  # the repeat with the median loop time
        ordered = sorted(summaries[name], key=lambda t: t["dem_loop"])
        return ordered[len(ordered) // 2]
    lock, over = middle("coupled"), middle("coupled_overlapped")
    exchange = exchange_seconds(lock)
    ratios = {
        "liggghts_pcdd / stock_liggghts": median["liggghts_pcdd"] / median["stock_liggghts"],
        "pcddfoam / stock_liggghts": median["pcddfoam"] / median["stock_liggghts"],
        "coupled / stock_liggghts": median["coupled"] / median["stock_liggghts"],
        "coupled_overlapped / stock_liggghts": median["coupled_overlapped"] / median["stock_liggghts"],
        "coupled / (liggghts_pcdd + pcddfoam)": median["coupled"] / (median["liggghts_pcdd"] + median["pcddfoam"]),
        "coupled_overlapped / liggghts_pcdd": median["coupled_overlapped"] / median["liggghts_pcdd"],
        "coupled_overlapped / coupled": median["coupled_overlapped"] / median["coupled"],
        **({"coupled / dpmfoam": median["coupled"] / median["dpmfoam"],
            "coupled_overlapped / dpmfoam": median["coupled_overlapped"] / median["dpmfoam"]}
           if "dpmfoam" in median else {}),
    }
    return {
        "variants": variants, "ratios": ratios,
        "exchange": {"share_of_wall": exchange / lock["dem_loop"], "seconds": exchange,
                     "ms_per_exchange": 1e3 * exchange / (dem_steps // case.interval),
                     "bytes_per_exchange": exchange_bytes(n, case.nx, case.ny)},
        "coupled_phases": lock["phases"], "coupled_overlapped_phases": over["phases"],
        "dem_profile": {"coupled": dem_profile(lock), "coupled_overlapped": dem_profile(over)},
        "projection_full_case1_minutes": {name: median[name] / sim_ms * 625.0 / 60.0
                                          for name in ("stock_liggghts", "liggghts_pcdd", "coupled",
                                                       "coupled_overlapped")},
    }


def target_values(states: dict, scale: dict | None, n: int) -> dict:
    """The value of each target there is, by (state, name)."""
    values = {(state, name): v for state, results in states.items() for name, v in results["ratios"].items()}
    for state, results in states.items():
        values[(state, "exchange share of the coupled wall time")] = results["exchange"]["share_of_wall"]
    if scale:
        values[("initial", "scaling exponent of liggghts-pcdd (2k-32k particles)")] = scale["exponent_time_vs_particles"]
        speedup = scale.get("speedup_2_ranks", {})
        if str(n) in speedup:
            values[("initial", "liggghts-pcdd speed-up on 2 ranks (8230 particles)")] = speedup[str(n)]
    return values


def run_suite(bench_dir: Path, *, dem_steps: int = 2000, repeats: int = 3, dpmfoam: bool = True,
              scaling_steps: int = 800, state_time: float = full_flow.STATE_TIME, echo=print) -> dict:
    case = bench_case(dem_steps)
    bench_dir = Path(bench_dir)
    state_dir = full_flow.make_state(bench_dir, state_time, echo=echo)
    places = full_flow.particle_places(full_flow.state_particles(state_dir))
    runs = {state: {k: [] for k in VARIANTS} for state in STATES}
    summaries = {state: {"coupled": [], "coupled_overlapped": []} for state in STATES}
    with tempfile.TemporaryDirectory(prefix="liggfoam-bench-") as tmp:
        folder = Path(tmp)
        for k in range(repeats):  # interleaved: a noisy spell of the machine hits every variant
            started = time.monotonic()
            _one_repeat(folder, case, state_dir, places, dem_steps, dpmfoam, runs, summaries)
            echo(f"repeat {k + 1}/{repeats}: {time.monotonic() - started:.0f} s")
        scale = scaling(folder, steps=scaling_steps, echo=echo) if scaling_steps else None
    states = {state: state_results(runs[state], summaries[state], case, dem_steps) for state in STATES}
    values = target_values(states, scale, case.n_particles)
    state_case = run_outputs.load_inputs(state_dir)
    results = {
        "machine": {"cpus": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M:%S")},
        "case": {"particles": case.n_particles, "dem_steps": dem_steps, "cfd_steps": dem_steps // case.interval,
                 "simulated_ms": dem_steps * case.dem_dt * 1e3, "inlet_velocity": case.inlet_velocity,
                 "repeats": repeats},
        "states": {state: {"what": STATES[state], **results} for state, results in states.items()},
        "full_flow_state": {"time_s": state_case.end_time, "particles": len(places[0]),
                            "mean_vy_m_s": float(np.mean(places[3])),
                            "made_in_s": run_outputs.load_summary(state_dir)["timings_s"]["wall"]},
        "targets": [{"state": state, "name": name, "value": values[(state, name)], "limit": limit,
                     "at_most": at_most,
                     "met": values[(state, name)] <= limit if at_most else values[(state, name)] >= limit}
                    for state, name, limit, at_most in TARGETS if (state, name) in values],
        "scaling": scale,
        "pcddfoam_alone": "replays the state's particles (a frozen bed) every CFD step",
        "dpmfoam_differences": list(dpmfoam_case.DIFFERENCES),
        "dpmfoam_parameters": asdict(dpmfoam_case.dpm_parameters(case)),
    }
    bench_dir.mkdir(parents=True, exist_ok=True)
    (bench_dir / "results.json").write_text(json.dumps(results, indent=1) + "\n")
    (bench_dir / "results.md").write_text(markdown(results))
    return results


def _by_coupled_run(title: str, what: str, columns: list[dict]) -> list[str]:
    """A table of seconds by part (the first column's), one column per
    coupled run: initial lockstep and overlapped, full flow the same."""
    lines = ["", title, "", f"| {what} | initial, lockstep | overlapped | full flow, lockstep | overlapped |",
             "|---|---:|---:|---:|---:|"]
    return lines + [f"| {k} | " + " | ".join(f"{c.get(k, 0.0):.3f}" for c in columns) + " |" for k in columns[0]]


def markdown(results: dict) -> str:
    case, states, ff = results["case"], results["states"], results["full_flow_state"]
    init, full = states["initial"], states["full_flow"]
    lines = [f"# liggfoam benchmark, {results['machine']['date']}, {results['machine']['cpus']} cores", "",
             f"{case['dem_steps']} DEM steps ({case['cfd_steps']} CFD steps, {case['simulated_ms']:.3g} ms "
             f"simulated) from each of two states of case 1 ({case['particles']} particles), median of "
             f"{case['repeats']} interleaved repeats:", "",
             f"- initial: {init['what']};",
             f"- full flow: {full['what']}: case 1 run to t = {ff['time_s']:g} s (made in {ff['made_in_s']:.0f} s, "
             f"once), {ff['particles']} particles at a mean v_y of {ff['mean_vy_m_s']:.3g} m/s.", "",
             "| state | target | value | limit | met |", "|---|---|---:|---:|---|"]
    lines += [f"| {t['state'].replace('_', ' ')} | {t['name']} | {t['value']:.3f} | "
              f"{'<=' if t.get('at_most', True) else '>='} {t['limit']:.3g} | {'yes' if t['met'] else 'NO'} |"
              for t in results["targets"]]
    lines += ["", "| variant | time loop [s], initial | full flow | wall per simulated ms [s], initial | full flow "
              "| particle-steps / s / core, initial | full flow |", "|---|---:|---:|---:|---:|---:|---:|"]
    for name, v in init["variants"].items():
        w = full["variants"].get(name)
        cell = (lambda key, f: f"{w[key]:{f}}" if w else "-")
        lines.append(f"| {name} | {v['seconds']:.3f} | {cell('seconds', '.3f')} | {v['wall_per_simulated_ms']:.3f} | "
                     f"{cell('wall_per_simulated_ms', '.3f')} | {v['particle_steps_per_second_per_core']:.3g} | "
                     f"{cell('particle_steps_per_second_per_core', '.3g')} |")
    lines += ["", "| ratio | initial | full flow |", "|---|---:|---:|"]
    lines += [f"| {k} | {v:.3f} | " + (f"{full['ratios'][k]:.3f}" if k in full["ratios"] else "-") + " |"
              for k, v in init["ratios"].items()]
    for label, st in (("initial", init), ("full flow", full)):
        ex, minutes = st["exchange"], st["projection_full_case1_minutes"]
        lines += ["", f"{label.capitalize()}: exchange (packing and transfer) {100 * ex['share_of_wall']:.1f} % of the "
                  f"lockstep wall time, {ex['ms_per_exchange']:.3f} ms per exchange, "
                  f"{ex['bytes_per_exchange']['dem_to_cfd']} + {ex['bytes_per_exchange']['cfd_to_dem']} bytes. "
                  f"Full case 1 (0.625 s) projected from it: {minutes['coupled_overlapped']:.1f} min overlapped, "
                  f"{minutes['coupled']:.1f} min lockstep; liggghts-pcdd alone {minutes['liggghts_pcdd']:.1f} min, "
                  f"stock LIGGGHTS {minutes['stock_liggghts']:.1f} min."]
    runs = ((init, "coupled"), (init, "coupled_overlapped"), (full, "coupled"), (full, "coupled_overlapped"))
    lines += _by_coupled_run("Where the DEM loop of the coupled runs goes [s]:", "part",
                             [st["dem_profile"][name] for st, name in runs])
    lines += _by_coupled_run("pcddFoam's phases in the coupled runs [s]:", "phase",
                             [st[f"{name}_phases"]["cfd"] for st, name in runs])
    lines += ["", f"pcddFoam alone {results['pcddfoam_alone']}.", ""]
    scale = results.get("scaling")
    if scale:
        lines += ["| particles | ranks | time loop [s] | s per particle-step |", "|---:|---:|---:|---:|"]
        lines += [f"| {r['particles']} | {r['ranks']} | {r['seconds']:.3f} | {r['seconds_per_particle_step']:.3g} |"
                  for r in scale["rows"]]
        lines += ["", f"liggghts-pcdd loop time ~ N^{scale['exponent_time_vs_particles']:.3f} "
                  f"({scale['steps']} steps, taller riser at case 1's solid fraction, initial state).", ""]
    lines += ["DPMFoam (initial state only) differs from the liggfoam case in:", ""]
    lines += [f"- {d}" for d in results["dpmfoam_differences"]]
    return "\n".join(lines) + "\n"
