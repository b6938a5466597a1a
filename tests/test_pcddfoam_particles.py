"""pcddFoam with particles (standalone, physics.md 3.1 and 3.3): PAF voidage
against the reference kernels and vectors, gas mass conservation with moving
particles, the momentum balance of a fixed bed with prescribed forces, the
interstitial velocity u0/eps of a uniform lattice, and the interpolation of
the gas to the particles."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from liggfoam.models import kernels as k
from liggfoam.base import paths
from liggfoam.inputs.foam_case import GasCase, mesh_case, run_gas_solver, write_case
from liggfoam.base.foam_io import read_internal_field, read_log_records, read_patch_field, time_folders
from liggfoam.coupling.vectors import VECTORS_DIR

R = 27e-6


def write_particles(path, x, y, radius, force=None):
    rows = np.column_stack([x, y, np.broadcast_to(radius, np.shape(x))]
                           + ([] if force is None else [np.asarray(force)]))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, rows, fmt="%.17g", header="x y radius [fx fy fz]")


def foam_cells(values, case: GasCase):
    """A cell field (OpenFOAM order i + nx j) as an (nx, ny) array."""
    return np.asarray(values).reshape(case.ny, case.nx).T


def read_particle_gas(folder):
    return np.loadtxt(folder / "particleGas", comments="#", ndmin=2)


def set_cell_velocity(case_dir, values):
    """0/U with the given cell values (n x 2 or n x 3, OpenFOAM cell order)."""
    u_file = case_dir / "0" / "U"
    values = np.asarray(values, float)
    rows = [(float(v[0]), float(v[1]), float(v[2]) if len(v) > 2 else 0.0) for v in values]
    body = "nonuniform List<vector> %d\n(\n%s\n)" % (len(rows), "\n".join(f"({a!r} {b!r} {c!r})" for a, b, c in rows))
    text = u_file.read_text()
    u_file.write_text(text.replace("uniform (0 0 0);\n\nboundaryField", body + ";\n\nboundaryField", 1))


def set_cell_pressure(case_dir, values):
    p_file = case_dir / "0" / "p"
    body = "nonuniform List<scalar> %d\n(\n%s\n)" % (len(values), "\n".join(repr(float(v)) for v in values))
    text = p_file.read_text()
    assert "internalField   uniform 0;" in text, "the template's 0/p"
    p_file.write_text(text.replace("internalField   uniform 0;", f"internalField   {body};", 1))


def gas_at_particles(case_dir):
    """pcddFoam -particleGasOnly: 0/particleGas and the cell fields gradP, Fp, eps."""
    result = subprocess.run([str(paths.executable("pcddFoam")), "-case", str(case_dir), "-particleGasOnly"],
                            capture_output=True, text=True, env=paths.openfoam_env())
    assert result.returncode == 0, result.stdout[-2000:]


def _paf_case(tmp_path, case, x, y, radius):
    case_dir = write_case(tmp_path / "case", case)
    write_particles(case_dir / "constant" / "particles", x, y, radius)
    mesh_case(case_dir)
    log = run_gas_solver(case_dir)
    return case_dir, log


def test_paf_of_the_riser_vector_set(tmp_path, pcdd_foam):
    vec = json.loads((VECTORS_DIR / "paf.json").read_text())["grids"]["riser"]
    case = GasCase(particle_source="file", cfd_dt=2e-6, end_time=2e-6, cfd_write_every=1)
    case_dir, _ = _paf_case(tmp_path, case, vec["x"], vec["y"], vec["radius"])
    last = time_folders(case_dir)[-1][1]
    eps2d = foam_cells(read_internal_field(last / "eps2D"), case)
    np.testing.assert_allclose(eps2d, 1.0 - np.array(vec["solid_fraction"]), rtol=0, atol=1e-12)
    eps = foam_cells(read_internal_field(last / "eps"), case)
    np.testing.assert_allclose(eps, np.array(vec["eps3d"]), rtol=0, atol=1e-12)
    # Solid area inside the riser: exact disc areas clipped by the walls.
    cell = (case.width / case.nx) * (case.height / case.ny)
    inside = sum(float(k.disc_rectangle_area(x, y, r, 0, case.width, 0, case.height))
                 for x, y, r in zip(vec["x"], vec["y"], vec["radius"]))
    assert ((1 - eps2d).sum() * cell) == pytest.approx(inside, rel=1e-12)


def test_paf_of_the_porosity_vector_set(tmp_path, pcdd_foam):
    vec = json.loads((VECTORS_DIR / "porosity.json").read_text())
    case = GasCase(width=vec["domain_width"], height=vec["domain_height"], probe_every=0, nx=8, ny=16,
                   particle_source="file", cfd_dt=2e-6, end_time=2e-6, cfd_write_every=1)
    case_dir, _ = _paf_case(tmp_path, case, vec["x"], vec["y"], R)
    eps2d = foam_cells(read_internal_field(time_folders(case_dir)[-1][1] / "eps2D"), case)
    want = 1 - k.paf_solid_fraction(vec["x"], vec["y"], R, np.linspace(0, case.width, 9),
                                    np.linspace(0, case.height, 17))
    np.testing.assert_allclose(eps2d, want, rtol=0, atol=1e-12)
    assert eps2d.min() < 0.6  # the close-packed cluster


@pytest.mark.parametrize("continuity", ["conserving", "mapped"])
def test_gas_mass_conserved_with_moving_particles(tmp_path, pcdd_foam, continuity):
    """200 particles moving 40 um per step (across cell faces) for 40 steps:
    inlet - outlet - d(gas volume)/dt below 1e-8 of the inlet flux each step.
    After the first step (the particles appear in it) none comes in or goes
    out, so with the conserving continuity the gas volume does not change
    (to 1e-9 of the inlet flux), although the mapped 3D porosity alone would
    change it every step; mapped, it does change."""
    steps, dt = 40, 2e-6
    case = GasCase(particle_source="series", cfd_dt=dt, end_time=steps * dt, cfd_write_every=20, gas_log_every=1,
                   inlet_velocity=1.7, continuity_volume=continuity)
    case_dir = write_case(tmp_path / "case", case)
    x0, y0 = k.random_packing(200, case.width, 0.03, 54e-6, seed=2)
    rng = np.random.default_rng(4)
    velocity = rng.normal(0, 1, (200, 2))
    velocity *= 20.0 / np.linalg.norm(velocity, axis=1)[:, None]  # 20 m/s: 40 um per step
    for n in range(steps + 1):
        x = np.clip(x0 + velocity[:, 0] * n * dt, R, case.width - R)
        y = y0 + velocity[:, 1] * n * dt + 0.005
        write_particles(case_dir / "constant" / "particleSeries" / f"{n * dt:.10g}", x, y, R)
    mesh_case(case_dir)
    log = run_gas_solver(case_dir)
    balance = read_log_records(log, "massBalance")
    assert len(balance) == steps
    inflow = case.inlet_velocity * case.width * case.diameter
    for step, rec in enumerate(balance, start=1):
        assert rec["inlet"] == pytest.approx(inflow, rel=1e-12)
        assert abs(rec["imbalance"]) < 1e-8 * inflow, f"step {step}: {rec}"
    moved = [rec["mappingSource"] if continuity == "conserving" else rec["dVgas/dt"] for rec in balance[1:]]
    assert sum(abs(m) > 1e-4 * inflow for m in moved) > steps // 2, "the mapped porosity changes every step"
    if continuity == "conserving":
        assert max(abs(rec["dVgas/dt"]) for rec in balance[1:]) < 1e-9 * inflow
    first, second = (read_internal_field(t / "eps") for t in [f for _, f in time_folders(case_dir)[1:3]])
    assert np.abs(first - second).max() > 0.01, "the particles moved across cells"


def _lattice(case: GasCase, per_cell_side: int = 2):
    """A square lattice, per_cell_side^2 discs inside every cell (none on a face)."""
    dx, dy = case.width / case.nx, case.height / case.ny
    offsets = (np.arange(per_cell_side) + 0.5) / per_cell_side
    xs = (np.arange(case.nx)[:, None] + offsets[None, :]).ravel() * dx
    ys = (np.arange(case.ny)[:, None] + offsets[None, :]).ravel() * dy
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return x.ravel(), y.ravel()


def test_fixed_bed_momentum_balance_and_interstitial_velocity(tmp_path, pcdd_foam):
    """A lattice filling the riser (uniform eps), each particle pushed up by the
    gas with a prescribed force; steady laminar flow. Steady momentum balance
    of the gas (y): momentum in - out + eps (p_in - p_out) A - wall shear
    - sum of particle forces - eps rho g V = 0, within 0.5 % of the particle
    forces; and the mean interstitial velocity is u0/eps at every height:
    cell rows within 1 %, and the inlet face (u0 is superficial, so its
    interstitial face value is u0/eps) to round-off. The first cell row,
    where the plug inflow meets the no-slip walls, is measured at its face:
    there the entrance pressure field makes cell-centre values differ from
    face fluxes by the Rhie-Chow term (3 % here, the same without particles)."""
    case = GasCase(inlet_velocity=0.05, cfd_dt=1e-3, end_time=0.5, cfd_write_every=250,
                   particle_source="file")
    x, y = _lattice(case)
    n = x.size
    eps_lattice = float(k.eps3d_from_eps2d(1 - 4 * np.pi * R**2 / ((case.width / case.nx) * (case.height / case.ny))))
    volume = case.width * case.height * case.diameter
    weight = eps_lattice * case.rho_gas * case.gravity * volume
    force = np.zeros((n, 3))
    force[:, 1] = 2.0 * weight / n  # total particle force: twice the gas weight
    case_dir = write_case(tmp_path / "case", case)
    write_particles(case_dir / "constant" / "particles", x, y, R, force)
    mesh_case(case_dir)
    log = run_gas_solver(case_dir)
    last = time_folders(case_dir)[-1][1]

    eps = read_internal_field(last / "eps")
    np.testing.assert_allclose(eps, eps_lattice, rtol=1e-12)
    exchange = read_log_records(log, "momentumExchange")
    assert exchange, "a momentumExchange line per step"

    rho, mu = case.rho_gas, case.mu_gas
    p_in = read_patch_field(last / "p", "inlet").mean() * rho  # kinematic -> Pa
    area = case.width * case.diameter
    u = read_internal_field(last / "U")
    uy = u[:, 1].reshape(case.ny, case.nx)
    phi_in = read_patch_field(last / "epsPhi", "inlet")
    phi_out = read_patch_field(last / "epsPhi", "outlet")
    u_out = np.atleast_2d(read_patch_field(last / "U", "outlet"))[:, 1]
    u_in = np.atleast_2d(read_patch_field(last / "U", "inlet"))[:, 1]  # uniform or per face
    momentum_in = -rho * (phi_in * u_in).sum()
    momentum_out = rho * (phi_out * u_out).sum()
    # Wall shear: eps mu du/dn with the solver's wall gradient (cell value over dx/2).
    dx = case.width / case.nx
    face = (case.height / case.ny) * case.diameter
    shear = eps_lattice * mu * ((uy[:, 0] + uy[:, -1]) / (dx / 2)).sum() * face
    particles = force[:, 1].sum()
    residual = momentum_in - momentum_out + eps_lattice * p_in * area - shear - particles - weight
    assert abs(residual) < 5e-3 * particles, (
        f"momentum balance off by {residual:.3e} N (particles {particles:.3e} N, weight {weight:.3e} N, "
        f"pressure {eps_lattice * p_in * area:.3e} N, shear {shear:.3e} N)")

    rows_mean = uy.mean(axis=1)
    np.testing.assert_allclose(rows_mean[1:], case.inlet_velocity / eps_lattice, rtol=0.01)
    np.testing.assert_allclose(u_in, case.inlet_velocity / eps_lattice, rtol=1e-12)
    assert -phi_in.sum() == pytest.approx(case.inlet_velocity * area, rel=1e-12)


def _riser_particles_in_every_edge_cell(case: GasCase, rng):
    """Random particles in every wall, inlet, outlet and corner cell, some at
    a wall exactly, and random ones inside."""
    dx, dy = case.width / case.nx, case.height / case.ny
    i, j = np.meshgrid(np.arange(case.nx), np.arange(case.ny), indexing="ij")
    edge = (i == 0) | (i == case.nx - 1) | (j == 0) | (j == case.ny - 1)
    ci, cj = i[edge], j[edge]
    x = (ci + rng.uniform(0, 1, ci.size)) * dx
    y = (cj + rng.uniform(0, 1, cj.size)) * dy
    x = np.concatenate([x, [R, case.width - R, R, case.width - R], rng.uniform(0, case.width, 60)])
    y = np.concatenate([y, [R, R, case.height - R, case.height - R], rng.uniform(0, case.height, 60)])
    return x, y


@pytest.mark.parametrize("scheme", k.COUPLING_WEIGHTS)
def test_the_gas_a_particle_feels_and_its_reaction_use_the_same_cells(tmp_path, pcdd_foam, scheme):
    """Random gas velocity and pressure per cell, random particle forces, a
    particle in every wall and corner cell. Consistency (physics.md 3.3): for
    each cell, sum over particles of weight x force = the cell's momentum
    source x its volume, and the gas at each particle = sum of weight x cell
    value, for U, grad(p) and the porosity, with the reference weights of
    liggfoam.models.kernels.coupling_weights (1e-12 of the largest value); so the
    power the gas gives the particles, sum_p F_p . U_p, equals what it loses,
    sum_c V_c Fp_c . U_c, to round-off."""
    case = GasCase(particle_source="file", nx=10, ny=12, height=3e-3, probe_every=0, coupling_weights=scheme)
    rng = np.random.default_rng(21)
    x, y = _riser_particles_in_every_edge_cell(case, rng)
    force = rng.normal(0, 1e-8, (x.size, 3))
    force[:, 2] = 0.0
    case_dir = write_case(tmp_path / "case", case)
    write_particles(case_dir / "constant" / "particles", x, y, R, force)
    n_cells = case.nx * case.ny
    u_cells = np.column_stack([rng.uniform(-0.5, 0.5, n_cells), rng.uniform(0.5, 2.5, n_cells), np.zeros(n_cells)])
    set_cell_velocity(case_dir, u_cells)
    set_cell_pressure(case_dir, rng.uniform(-50, 50, n_cells))  # kinematic [m2/s2]
    mesh_case(case_dir)
    gas_at_particles(case_dir)
    gas = read_particle_gas(case_dir / "0")
    fp = np.atleast_2d(read_internal_field(case_dir / "0" / "Fp"))
    grad_p = np.atleast_2d(read_internal_field(case_dir / "0" / "gradP"))
    eps = read_internal_field(case_dir / "0" / "eps")
    volume = (case.width / case.nx) * (case.height / case.ny) * case.diameter
    power_particles = float((force * gas[:, 2:5]).sum())
    power_gas = float((fp * u_cells).sum() * volume)
    cells, weights = k.coupling_weights(x, y, np.linspace(0, case.width, case.nx + 1),
                                        np.linspace(0, case.height, case.ny + 1), scheme)
    deposit = np.zeros((n_cells, 3))
    for c in range(4):
        np.add.at(deposit, cells[:, c], weights[:, c, None] * force)
    np.testing.assert_allclose(fp * volume, deposit, rtol=0, atol=1e-12 * np.abs(force).max())

    def at_particles(cell_values):
        return sum(weights[:, c, None] * np.atleast_2d(cell_values.T).T[cells[:, c]] for c in range(4))

    np.testing.assert_allclose(gas[:, 2:5], at_particles(u_cells), rtol=0, atol=1e-12 * np.abs(u_cells).max())
    np.testing.assert_allclose(gas[:, 5:8], at_particles(grad_p), rtol=0, atol=1e-12 * np.abs(grad_p).max())
    np.testing.assert_allclose(gas[:, 8], at_particles(eps[:, None])[:, 0], rtol=0, atol=1e-12)
    assert power_particles == pytest.approx(power_gas, rel=1e-12)
    assert np.abs(grad_p).max() > 1e3, "a pressure gradient to carry"


def test_bilinear_weights_reproduce_a_linear_field_inside_the_centres(tmp_path, pcdd_foam):
    """couplingWeights bilinear: a linear U is met at particles within the
    hull of the cell centres (1e-10), and held at the outermost centres' value
    beyond them (no wall value)."""
    case = GasCase(particle_source="file", coupling_weights="bilinear")
    dx, dy = case.width / case.nx, case.height / case.ny
    xc, yc = (np.arange(case.nx) + 0.5) * dx, (np.arange(case.ny) + 0.5) * dy
    X, Y = np.meshgrid(xc, yc)

    def field(x, y):
        return np.stack([0.2 + 300.0 * x - 4.0 * y, 1.0 - 100.0 * x + 25.0 * y], axis=-1)

    rng = np.random.default_rng(5)
    px = np.concatenate([rng.uniform(xc[0], xc[-1], 40), [dx / 4]])
    py = np.concatenate([rng.uniform(yc[0], yc[-1], 40), [yc[40]]])
    case_dir = write_case(tmp_path / "case", case)
    write_particles(case_dir / "constant" / "particles", px, py, 1e-7)
    set_cell_velocity(case_dir, field(X.ravel(), Y.ravel()))
    mesh_case(case_dir)
    gas_at_particles(case_dir)
    gas = read_particle_gas(case_dir / "0")
    np.testing.assert_allclose(gas[:40, 2:4], field(px[:40], py[:40]), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(gas[40, 2:4], field(xc[0], yc[40]), rtol=1e-10)
