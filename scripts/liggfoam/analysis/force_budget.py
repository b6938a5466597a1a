"""What carries the solids: their vertical force budget from the particle
snapshots (post, physics.md 4 of the toolkit's docs).

For every particle of every snapshot in the statistics interval, the
vertical forces of the step the snapshot was written at: the drag (fix
pcdd/drag), the pressure-gradient force -V_p dp/dy (the gas's force fix
pcdd/drag added at that step less the drag), the weight -m g, and the rest
of the whole force LIGGGHTS holds (contacts, walls, van der Waals: fy less
the others). Time means per
particle in units of its weight, by the gas porosity at the particle (dense
plug, intermediate, dilute: the thresholds budget_dense_eps and
budget_dilute_eps) and by the cell column's distance from the nearer wall.
Snapshots written before the budget's columns (fy, the gas's force, the
gas porosity at the particle) give none.
"""

from __future__ import annotations

import math

import numpy as np

from ..runs import run_outputs

#: The terms of the budget, as the table's columns.
TERMS = ("drag", "pressure", "contacts_walls_vdw", "weight", "net")


def particle_forces(particles, density: float, gravity: float) -> dict[str, np.ndarray]:
    """The vertical forces on each particle of one snapshot [N], and its weight m g."""
    volume = 4.0 / 3.0 * math.pi * particles["radius"] ** 3
    mass = density * volume
    drag = particles["drag_y"]
    if "gas_force_y" in particles.columns:
        pressure = particles["gas_force_y"] - drag  # -V_p dp/dy as fix pcdd/drag added it
    else:
        pressure = -volume * particles["gradp_y"]
    weight = -mass * gravity
    net = particles["force_y"]
    return {"drag": drag, "pressure": pressure, "contacts_walls_vdw": net - drag - pressure - weight,
            "weight": weight, "net": net, "mg": mass * gravity}


def solids_force_budget(case, snapshots, t_from: float) -> dict | None:
    """The budget over the snapshots (step, path) at t >= t_from; None if
    they lack its columns. Per class: its share of the particle samples and
    each term's mean per particle over m g; 'total_N': the time mean of the
    sum over the riser's particles of each term [N]."""
    dx = case.width / case.nx
    columns = case.nx // 2 + case.nx % 2
    classes = ("dense", "intermediate", "dilute")
    sums = {name: {t: 0.0 for t in TERMS} | {"samples": 0} for name in ("all", *classes)}
    by_wall = [{t: 0.0 for t in TERMS} | {"samples": 0} for _ in range(columns)]
    totals = {t: 0.0 for t in TERMS}
    used = 0
    for step, path in snapshots:
        if step * case.dem_dt < t_from - 1e-12:
            continue
        particles = run_outputs.read_particles(path, case.dem_dt)
        if not any(all(c in particles.columns for c in layout)
                   for layout in (run_outputs.BUDGET_COLUMNS, run_outputs.BUDGET_COLUMNS_WITH_GRADIENT)):
            return None
        forces = particle_forces(particles, case.density, case.gravity)
        eps = particles["cell_eps"]
        kind = np.where(eps < case.budget_dense_eps, 0, np.where(eps < case.budget_dilute_eps, 1, 2))
        column = np.minimum(np.minimum(particles["x"], case.width - particles["x"]) // dx, columns - 1).astype(int)
        groups = [(sums["all"], np.ones(len(particles), bool))]
        groups += [(sums[name], kind == k) for k, name in enumerate(classes)]
        groups += [(by_wall[c], column == c) for c in range(columns)]
        in_weights = {term: forces[term] / forces["mg"] for term in TERMS}
        for term in TERMS:
            totals[term] += float(np.sum(forces[term]))
        for acc, members in groups:
            acc["samples"] += int(np.sum(members))
            for term in TERMS:
                acc[term] += float(np.sum(in_weights[term][members]))
        used += 1
    if not used:
        return None

    def means(acc: dict) -> dict:
        n = acc["samples"]
        return {"share": n / sums["all"]["samples"] if sums["all"]["samples"] else None,
                **{t: acc[t] / n if n else None for t in TERMS}}

    return {
        "snapshots": used,
        "unit": "per particle, in its weight m g (weight = -1); total_N: sum over the riser [N]",
        "thresholds": {"dense_below": case.budget_dense_eps, "dilute_from": case.budget_dilute_eps},
        "by_porosity": {name: means(sums[name]) for name in ("all", *classes)},
        "by_wall_distance": [{"cells_from_wall": c, **means(acc)} for c, acc in enumerate(by_wall)],
        "total_N": {t: v / used for t, v in totals.items()},
    }


def budget_rows(budget: dict) -> list[list]:
    """The budget as table rows: group, class, share, then TERMS."""
    rows = [["porosity", name, v["share"], *(v[t] for t in TERMS)] for name, v in budget["by_porosity"].items()]
    rows += [["cells_from_wall", str(v["cells_from_wall"]), v["share"], *(v[t] for t in TERMS)]
             for v in budget["by_wall_distance"]]
    return rows
