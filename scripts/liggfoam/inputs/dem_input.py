"""The LIGGGHTS input of a case: a run from its initial packing, and one
continued from a checkpoint's restart file."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from .liggghts_pieces import create_particles, header, pseudo_2d, walls

if TYPE_CHECKING:
    from .case import RunCase

# Settings a LIGGGHTS restart file does not keep (or not all of: pair gran
# loses some of its model settings, measured): given again when a run
# continues. The contact histories survive a pair_style given again.
_NOT_IN_RESTART_FILES = ("communicate", "neighbor", "neigh_modify", "pair_style", "pair_coeff", "fix ", "compute ",
                         "timestep", "variable", "thermo", "dump")
CHECKPOINT_RESTARTS = "checkpoints/dem.*.restart"  # relative to RUN_DIR/dem
STOP_FILE = "STOP"  # in RUN_DIR: fix couple/socket stops at its next exchange with a checkpoint
#: The particle snapshot's columns (LIGGGHTS's names) and their print
#: formats; run_outputs.DUMP_NAMES gives the readers' names.
DUMP_COLUMNS = {"id": "%d", "x": "%.10g", "y": "%.10g", "vx": "%.10g", "vy": "%.10g", "radius": "%.6g",
                "f_drag[1]": "%.8g", "f_drag[2]": "%.6g", "f_drag[3]": "%.6g", "fy": "%.8g", "f_drag[18]": "%.8g",
                "f_drag[23]": "%.8g"}


def new_run(case: RunCase, address: str) -> str:
    """The LIGGGHTS input of a run from its initial packing: the box and
    contacts, the particles, the toolkit's fixes, the output, the runs."""
    h = case.smoothing_factor * case.diameter
    x, y = case.initial_packing()
    return (f"# liggfoam run of case {case.name}: generated, do not edit (edit case.toml)\n"
            + header(case.width, case.height, case.material, ghost_reach=3 * h if case.dem_ranks > 1 else None,
                     pair_reach=case.diameter + (case.vdw_cut_off_gap if case.hamaker > 0 else 0.0),
                     periodic_y=case.riser == "periodic")
            + _contacts(case)
            + f"timestep        {case.dem_dt!r}\n"
            + create_particles(x, y, case.material)
            + _fixes(case, address)
            + _output(case)
            + run_commands(case, 0))


def _contacts(case: RunCase) -> str:
    """Particle pairs (contact, and vdW when H_a > 0) and the walls."""
    mat, cut = case.material, case.vdw_cut_off_gap
    if case.hamaker > 0:
        pair = (f"pair_style      hybrid/overlay gran {mat.contact_model} "
                f"vdw/hamaker {case.hamaker!r} h0 {case.vdw_h0!r} cutgap {cut!r}\n"
                "pair_coeff      * * gran\npair_coeff      * * vdw/hamaker\n")
        faces = "xlo xhi ylo" if case.inlet_vdw else "xlo xhi"
        wall_vdw = f"fix             wallvdw all wall/vdw {case.hamaker!r} h0 {case.vdw_h0!r} cutgap {cut!r} walls {faces}\n"
    else:
        pair = f"pair_style      gran {mat.contact_model}\npair_coeff      * *\n"
        wall_vdw = ""
    open_riser = case.riser != "periodic"
    return (pair + walls(case.width, case.height, mat, top=open_riser and case.feed_mode == "closed",
                         bottom=open_riser, store_force=case.wall_forces)
            + wall_vdw)


def drag_fix(case: RunCase) -> str:
    """The fix pcdd/drag line of the case's drag (no gas: the coupling gives it), without the newline."""
    h = case.smoothing_factor * case.diameter
    return (f"fix             drag all pcdd/drag {case.drag_choice.liggghts_words()} rho_g {case.rho_gas!r} "
            f"mu_g {case.mu_gas!r} h {h!r} eps_min {case.eps_min!r} every {case.interval} "
            f"mirror {case.mirror} max_overlap {case.max_overlap!r}"
            + (f" lambda {case.pcdd_lambda!r}" if case.pcdd_lambda > 0 else ""))


def _fixes(case: RunCase, address: str) -> str:
    """Drag, gravity, the outlet and feed (none in a periodic riser), the
    coupling, the integration, the slab."""
    zone = case.feed_zone_height if case.feed_zone_height > 0 else case.height
    feed = (f"mode rate {case.feed_rate} {case.interval} {case.feed_target}"
            if case.feed_mode == "rate" else "mode refill")
    # closed: the top is a wall below the removal plane, so nothing leaves
    outlet = f" outlet {2 * case.height!r}" if case.feed_mode == "closed" else ""
    return (drag_fix(case) + "\n"
            + f"fix             gravity all gravity {case.gravity!r} vector 0.0 -1.0 0.0\n"
            + (f"fix             feed all riser/feed{outlet} zone 0.0 {zone!r} {feed} seed {case.seed} "
               f"velocity 0.0 {float(case.feed_velocity)!r} "
               f"window {case.flux_window!r} wait {case.outlet_wait} flux outlet_flux.csv "
               "removals outlet_removed.csv\n" if case.riser != "periodic" else "")
            + f"fix             couple all couple/socket {address} drag drag grid {case.nx} {case.ny} "
              f"interval {case.interval} timeout {case.timeout!r} "
              f"capacity {max(case.n_particles, case.feed_target) * 2} "
              f"schedule {case.coupling_schedule} stop ../{STOP_FILE} {CHECKPOINT_RESTARTS}\n"
            + "fix             integrate all nve/sphere\n" + pseudo_2d())


def _output(case: RunCase) -> str:
    """The progress columns (thermo) and the particle snapshots."""
    # walls 0, 1, 2: x = 0, x = D, y = 0 (liggghts_pieces.walls; a periodic
    # riser has no wall 2)
    walls = range(2 if case.riser == "periodic" else 3)
    wall_force_means = (
        "compute         wallfsum all reduce sum " + " ".join(f"f_force_wall{n}[2]" for n in walls) + "\n"
        f"fix             wallf all ave/time 1 {case.thermo_every} {case.thermo_every} "
        + " ".join(f"c_wallfsum[{n + 1}]" for n in walls) + "\n" if case.wall_forces else "")
    # (an id short enough for LIGGGHTS's eight-character column headers)
    wall_force_columns = "".join(f" f_wallf[{n + 1}]" for n in walls) if case.wall_forces else ""
    # a periodic riser has no feed (fix riser/feed's columns)
    feed_columns = "" if case.riser == "periodic" else " f_feed[1] f_feed[2] f_feed[4] f_feed[5]"
    # No 'dump_modify sort id': LIGGGHTS 3.8 sizes its sort buffer by the
    # ids of the first dump and writes past it once fed particles get
    # larger ids (seen under valgrind). Readers sort by id themselves.
    # One file per snapshot (dump/particles_STEP.txt), so that each is
    # complete once the next one appears: the launcher turns them into
    # VTK while the run goes. f_drag[1] is eps_i, [2..3] the drag: LIGGGHTS
    # 3.8 cannot rename a dump column, and an atom-style variable of
    # f_drag[1] takes the fix's global vector, not its per-particle column
    # (measured: the same value for every particle), so the names are the
    # VTK files' and the readers'.
    # fy: the whole force on the particle at the step (drag, -V_p grad p,
    # gravity, contacts, walls, vdW); f_drag[18] the gas's force added at
    # the step (drag - V_p dp/dy); f_drag[23] the gas porosity at the
    # particle those forces were prepared with: the solids' force budget.
    dump = (f"dump            particles all custom {case.dump_every} dump/particles_*.txt "
            + " ".join(DUMP_COLUMNS) + "\n"
            + 'dump_modify     particles format "' + " ".join(DUMP_COLUMNS.values()) + '"\n'
            if case.dump_every else "")
    return ("variable        vym equal vcm(all,y)\n"
            + wall_force_means
            + f"thermo_style    custom step time atoms{feed_columns} v_vym f_drag "
              f"f_drag[4] f_couple[1] f_couple[2] f_couple[3]{wall_force_columns} cpu\n"
            # flush: the progress line and 'liggfoam post' read the log while the run goes
            + f"thermo_modify   format float %.10g flush yes\nthermo          {case.thermo_every}\n"
            + dump)


def run_commands(case: RunCase, start: int) -> str:
    """The run commands from DEM step `start` on. With checkpoints, one
    run per checkpoint interval and a write_restart after each: between
    runs LIGGGHTS packs the contact histories up to date (a restart file
    written inside a run holds those of the step before), and the
    continued run's set-up is then the one the uninterrupted run does.
    A restart file of step S is written before the exchange of S; it goes
    with pcddFoam's time folder of the same time."""
    ends = [s for s in case.checkpoint_steps() if s > start] or [case.dem_steps]
    lines = [f"run             {end}{' upto' if start or n else ''}\n"
             + (f"write_restart   {CHECKPOINT_RESTARTS.replace('*', str(end))}\n"
                if case.checkpoint_exchanges else "") for n, end in enumerate(ends)]
    return "".join(lines)


def resumed_run(case: RunCase, address: str, restart_file: str) -> str:
    """The LIGGGHTS input that continues a run from a restart file: the
    restart holds the box, the particles, the pair style and the fixes'
    saved states; every setting it does not hold is given again, as in
    the original input, and fix riser/feed appends to its files."""
    lines = new_run(case, address).splitlines()
    before = [line for line in lines if line.startswith(("atom_style", "atom_modify", "newton", "units"))]
    after = [line + " append yes" if " riser/feed " in line else line for line in lines
             if line.startswith(_NOT_IN_RESTART_FILES)]
    step = int(re.search(r"dem\.(\d+)\.restart$", restart_file).group(1))
    return (f"# liggfoam run of case {case.name} continued from {restart_file}: generated, do not edit\n"
            "log             log.liggghts append\n" + "\n".join(before)
            + f"\nread_restart    {restart_file}\n" + "\n".join(after) + "\n" + run_commands(case, step))
