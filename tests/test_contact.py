"""Contacts of physics.md 3.4 with LIGGGHTS's hooke/stiffness and the damping
derived from the restitution in liggfoam.models.contact: the measured normal
restitution of a head-on particle-particle impact and of a particle-wall
impact is 0.9 within 0.01; with van der Waals, a pair sticks below the
critical impact speed and separates above it, that speed taken from the
two-body equation integrated with the reference forces (5 %)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from liggfoam.models import kernels as k
from liggfoam.inputs.liggghts_pieces import Material, create_particles, header, walls

from liggghts_runs import printed, run_liggghts

MAT = Material()
R = MAT.diameter / 2
HAMAKER, CUT_GAP, DT = 1e-20, R, 2.5e-7
BOX = (2e-3, 1e-3)


def _two_particles(gap0: float, speed: float, vdw: bool, run_steps: int) -> str:
    """Two particles on the line y = const, approaching at relative `speed`."""
    speed, gap0 = float(speed), float(gap0)
    x1 = 1e-3 - R - 0.5 * gap0
    x2 = 1e-3 + R + 0.5 * gap0
    pair = ("pair_style      hybrid/overlay gran model hooke/stiffness tangential history "
            f"vdw/hamaker {HAMAKER!r} h0 {k.H0!r} cutgap {CUT_GAP!r}\npair_coeff      * * gran\n"
            "pair_coeff      * * vdw/hamaker\n") if vdw else (
            "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n")
    return (header(*BOX, MAT) + pair + f"timestep        {DT!r}\n"
            + create_particles([x1, x2], [5e-4, 5e-4], MAT)
            + f"set             atom 1 vx {0.5 * speed!r}\nset             atom 2 vx {-0.5 * speed!r}\n"
            + "fix             integrate all nve/sphere\n"
            + "variable        gap equal x[2]-x[1]-2*" + repr(R) + "\n"
            + "variable        vrel equal vx[2]-vx[1]\n"
            + f"run             {run_steps}\n"
            + 'print           "FINAL ${gap} ${vrel}"\n')


def test_particle_particle_restitution(tmp_path):
    speed = 0.2
    t_c = np.pi / np.sqrt(MAT.kn / (MAT.mass / 2))
    steps = int((2e-6 / speed + 3 * t_c) / DT)  # approach 1 um, contact, a little beyond
    text = run_liggghts(tmp_path, _two_particles(1e-6, speed, False, steps))
    gap, vrel = printed(text, "FINAL")
    assert gap > 0, "the particles should have separated"
    assert vrel / speed == pytest.approx(MAT.restitution, abs=0.01)


def test_particle_wall_restitution(tmp_path):
    speed = 0.2
    script = (header(*BOX, MAT)
              + "pair_style      gran model hooke/stiffness tangential history\npair_coeff      * *\n"
              + walls(*BOX, MAT) + f"timestep        {DT!r}\n"
              + create_particles([1e-3], [R + 1e-6], MAT)
              + f"set             atom 1 vy {-speed!r}\n"
              + "fix             integrate all nve/sphere\n"
              + "variable        vy equal vy[1]\n"
              + f"run             {int((1e-6 / speed + 3 * np.pi / np.sqrt(MAT.kn / MAT.mass)) / DT)}\n"
              + 'print           "FINAL ${vy}"\n')
    vy, = printed(run_liggghts(tmp_path, script), "FINAL")
    assert vy / speed == pytest.approx(MAT.restitution, abs=0.01)


def _separates(speed: float) -> bool:
    """Reference two-body equation for the gap s between the surfaces:
    m_eff s'' = -F_vdW(s) + (s < 0) (-k s - c s'), c = gamma_pp m_eff; start
    at the cut-off gap with closing speed `speed`. Separates if, after the
    first contact, s climbs back to the cut-off gap."""
    m_eff = MAT.mass / 2
    c = MAT.gammas()[0] * m_eff

    def rhs(_t, state):
        s, ds = state
        force = -float(k.vdw_force(s, HAMAKER, MAT.diameter, cutoff=CUT_GAP))
        if s < 0:
            force += -MAT.kn * s - c * ds
        return [ds, force / m_eff]

    def leave(_t, state):
        return state[0] - CUT_GAP
    leave.terminal, leave.direction = True, 1

    def turn(_t, state):
        return state[1]
    turn.terminal, turn.direction = True, -1  # s' from + to -: falls back, stuck

    def touch(_t, state):
        return state[0]
    touch.terminal = True

    def event_state(sol):
        return sol.t_events[0][0], sol.y_events[0][0]

    tol = dict(rtol=1e-10, atol=[1e-15, 1e-12])
    # Free approach through the vdW range to contact, the contact (steps well
    # below its duration), then the way out: back past the cut-off or not.
    touch.direction = -1
    approach = solve_ivp(rhs, (0, 10.0), [CUT_GAP, -speed], events=[touch], **tol)
    t0, state = event_state(approach)
    touch.direction = 1
    contact_time = np.pi / np.sqrt(MAT.kn / m_eff)  # an undamped half period
    contact = solve_ivp(rhs, (t0, t0 + 5 * contact_time), state, events=[touch], max_step=5e-8,
                        first_step=1e-10, **tol)
    if not len(contact.t_events[0]):
        return False  # still in contact after five contact times: stuck
    t1, state = event_state(contact)
    state = np.array(state) + np.array([1e-18, 0.0])  # just out of contact
    out = solve_ivp(rhs, (t1, t1 + 10.0), state, events=[leave, turn], **tol)
    return len(out.t_events[0]) > 0


def _critical_speed() -> float:
    lo, hi = 1e-4, 0.1
    assert not _separates(lo) and _separates(hi)
    for _ in range(25):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if _separates(mid) else (mid, hi)
    return np.sqrt(lo * hi)


def test_vdw_sticking_below_critical_speed_separating_above(tmp_path):
    v_c = _critical_speed()
    print(f"\n  critical impact speed (reference two-body equation): {v_c:.6g} m/s")
    for factor, expect_apart in ((0.95, False), (1.05, True)):
        speed = factor * v_c
        # Through the vdW range, the contact, and part of the way out; then the
        # energy decides: kinetic energy of the relative motion against the
        # work the vdW force still does up to the cut-off gap.
        steps = int(1.5 * CUT_GAP / speed / DT)
        folder = tmp_path / f"v{factor}"
        folder.mkdir()
        text = run_liggghts(folder, _two_particles(CUT_GAP * (1 + 1e-6), speed, True, steps))
        gap, vrel = printed(text, "FINAL")
        if gap <= k.H0:
            apart = False  # in contact (at rest: the overlap where spring and vdW balance)
        else:
            remaining_work = HAMAKER * MAT.diameter / 24 * (1 / gap - 1 / CUT_GAP) if gap < CUT_GAP else 0.0
            apart = vrel > 0 and 0.5 * (MAT.mass / 2) * vrel**2 > remaining_work
        assert apart == expect_apart, (f"at {factor} x v_c = {speed:.4g} m/s: gap {gap:.3g} m, "
                                       f"relative speed {vrel:.3g} m/s")
