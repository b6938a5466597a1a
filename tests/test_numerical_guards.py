"""Numerical guards: a value that is not finite, or a particle
outside the riser, stops the coupled run at the exchange where it appears,
with the step, the particle or cell and the value named, and both codes
stop."""

from __future__ import annotations

import os

import numpy as np

from liggfoam.base import foam_io
from liggfoam.models import kernels
from liggfoam.runs import run_outputs
from liggfoam.coupling import protocol as p
from liggfoam.inputs.case import load_case
from liggfoam.runs.run_folder import prepare_run
from liggfoam.coupling.peers import FixedBedDem, ReferenceCfd

from test_coupled_run import SMOKE, _dem_hello, _hello, _pcddfoam_listening, _run_dem_against


class _NanGasAt(ReferenceCfd):
    """A CFD peer whose gas velocity at one particle is NaN at one step."""

    def __init__(self, hello, step, index):
        super().__init__(hello, gas_velocity=(0.0, 1.0, 0.0))
        self.bad_step, self.index = step, index

    def gas_at(self, frame, step):
        u, gradp = super().gas_at(frame, step)
        if step == self.bad_step:
            u[self.index, 1] = np.nan
        return u, gradp


def test_nan_in_the_gas_stops_the_dem_at_that_exchange(tmp_path):
    case = load_case(SMOKE, {"end_time": 0.2e-3, "timeout": 10.0})
    address = f"unix:{tmp_path}/nan.sock"
    peer = _NanGasAt(_hello(case), step=7, index=12)
    run_dir, dem, result = _run_dem_against(tmp_path, case, lambda: peer.serve(address, timeout=10), address)
    assert dem.returncode != 0
    # ids are 1.. in order at the start: index 12 is particle 13
    assert "CFD_TO_DEM of step 7: gas velocity of particle 13 (component 1) is nan" in dem.stdout, dem.stdout[-1500:]
    assert "error" in result  # the peer was told (ERROR frame) and stopped too
    # The particles as the guard found them: a snapshot of that step (the
    # seventh exchange, DEM step 48), before the bad gas was applied.
    log = (run_dir / "dem" / "log.liggghts").read_text()
    assert "the particles at the stop are in the snapshot of step 48" in log
    snapshot = run_outputs.read_particles(run_dir / "dem" / "dump" / "particles_48.txt", case.dem_dt)
    assert len(snapshot) == 200 and np.isfinite(snapshot["vx"]).all()


def _fixed_bed(case, n=150):
    x, y = kernels.random_packing(n, case.width, case.height, case.diameter, seed=5)
    return FixedBedDem(_dem_hello(case), x, y, case.diameter / 2)


def _cfd_log(run_dir):
    return (run_dir / "cfd" / "log.pcddFoam").read_text(errors="replace")


class _BadBedAt(FixedBedDem):
    """A fixed bed whose frame of one step carries a bad value."""

    def __init__(self, base, step, change):
        super().__init__(base.hello, base.positions[:, 0], base.positions[:, 1], base.radius)
        self.bad_step, self.change = step, change

    def frame(self, step):
        frame = super().frame(step)
        if step == self.bad_step:
            self.change(frame)
        return frame


def _run_bad_bed(tmp_path, change, env=None):
    case = load_case(SMOKE, {"end_time": 0.1e-3})
    run_dir = prepare_run(case, tmp_path / "run")
    address = f"unix:{tmp_path}/bed.sock"
    saved = dict(os.environ)
    os.environ.update(env or {})
    try:
        cfd = _pcddfoam_listening(run_dir, address)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    dem = _BadBedAt(_fixed_bed(case), step=5, change=change)
    try:
        dem.run(address, exchanges=20, timeout=10)
        raised = None
    except p.ProtocolError as e:
        raised = str(e)
    assert cfd.wait(30) != 0
    return run_dir, raised


def test_nan_in_a_particle_force_stops_pcddfoam(tmp_path):
    def nan_force(frame):
        frame.find("force").data[3 * 3 + 1] = np.nan  # particle id 4, y
    run_dir, raised = _run_bad_bed(tmp_path, nan_force)
    message = "DEM_TO_CFD of step 5: force of particle 4 (component 1) is nan"
    assert message in _cfd_log(run_dir)
    assert raised and message in raised  # the DEM side hears why


def test_particle_through_a_wall_stops_pcddfoam(tmp_path):
    def through_wall(frame):
        frame.find("x").data[3 * 9] = -1e-4  # particle id 10, x below the left wall
    run_dir, raised = _run_bad_bed(tmp_path, through_wall)
    assert "DEM_TO_CFD of step 5: particle 10 at x = -0.0001 m" in _cfd_log(run_dir)
    assert "left the riser" in raised


def test_gas_that_diverges_stops_pcddfoam_at_that_step(tmp_path):
    """A force too large for the gas (1e300 N on one particle) makes its
    momentum source infinite: with OpenFOAM's floating-point traps off, the
    guard before the gas solve names the step, the cell and the value; with
    them on (the default), the trap stops pcddFoam and the DEM side hears of
    it. (U and p are checked the same way after each solve.)"""
    def huge_force(frame):
        frame.find("force").data[3 * 20 + 1] = 1e300
    run_dir, raised = _run_bad_bed(tmp_path, huge_force, env={"FOAM_SIGFPE": "false"})
    log = _cfd_log(run_dir)
    assert "time step 5 (t = " in log and "particle momentum source Fp in cell 23" in log and "inf" in log, log[-2000:]
    assert raised and "time step 5" in raised
    # The fields as the guard found them, for inspection: the source with
    # the infinite value in cell 23.
    fault = run_dir / "cfd" / "1e-05"
    assert "pcddFoam: the fields at the fault are in" in log and (fault / "Fp").is_file()
    assert not np.isfinite(foam_io.read_internal_field(fault / "Fp")[23]).all()
    run_dir, raised = _run_bad_bed(tmp_path / "traps", huge_force)
    assert raised  # the DEM side stopped too (ERROR or closed connection)


# --- limits set by the case ---------------------------------------------------------

def _failed_run(tmp_path, **limits):
    from liggfoam.runs.launch import run
    case = load_case(SMOKE, {"end_time": 1e-3, "timeout": 10.0, **limits})
    summary = run(case, tmp_path / "run", echo=lambda *a, **k: None)
    assert summary["status"] == "failed"
    return summary, " ".join(summary["messages"])


def test_gas_courant_above_the_case_limit_stops_the_run(tmp_path):
    summary, messages = _failed_run(tmp_path, max_courant=1e-4)
    assert "gas Courant number" in messages and "above maxCourant 0.0001" in messages, messages
    assert "time step 1 " in messages  # the first step already


def test_particle_step_above_the_case_limit_stops_the_run(tmp_path):
    # At rest nothing moves; the first exchange with |v| dt / d_p > 1e-6 stops it.
    summary, messages = _failed_run(tmp_path, max_particle_cfl=1e-6)
    assert "of its diameter per DEM step" in messages and "above max_particle_cfl 1e-06" in messages, messages
    assert "DEM_TO_CFD of step " in messages and "DEM_TO_CFD of step 1:" not in messages


def test_contact_overlap_above_the_case_limit_stops_the_run(tmp_path):
    summary, messages = _failed_run(tmp_path, max_overlap=1e-4)
    assert "overlap by" in messages and "above max_overlap 0.01 %" in messages, messages
    assert summary["exit_status"]["cfd"] != 0  # pcddFoam stopped with it
