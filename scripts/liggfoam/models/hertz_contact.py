"""Contact parameters of OpenFOAM's pairSpringSliderDashpot (the Hertzian
spring-dashpot of DPMFoam's colliding cloud), chosen to match a LIGGGHTS
linear contact: the same contact time at a reference impact speed and the
same restitution.

OpenFOAM's normal force between spheres of effective radius R and mass M:

    F = kN d^b - alpha sqrt(M kN) d^(1/4) d',   kN = 4/3 sqrt(R) E*,  b = 3/2,
    E* = E / (2 (1 - nu^2))  (equal materials).

The undamped contact of relative speed v lasts t_c = 2.868 (M^2 / (R E*^2 v))^(1/5);
with this damping (Tsuji et al. 1992) the restitution depends on alpha only,
found here by integrating the collision (no closed form).
"""

from __future__ import annotations

import math

from scipy.integrate import solve_ivp
from scipy.optimize import brentq

HERTZ_TIME_FACTOR = 2.868  # t_c (R E*^2 v / M^2)^(1/5) of the undamped Hertz contact


def estar_for_contact_time(contact_time: float, effective_mass: float, effective_radius: float,
                           speed: float) -> float:
    """E* [Pa] for which an undamped Hertz contact at relative speed `speed` lasts contact_time."""
    return math.sqrt(effective_mass**2 / (effective_radius * speed)
                     * (HERTZ_TIME_FACTOR / contact_time) ** 5)


def youngs_modulus(estar: float, poisson: float) -> float:
    """E of two equal materials with this E* (OpenFOAM's E* = E / (2 (1 - nu^2)))."""
    return 2.0 * (1.0 - poisson**2) * estar


def hertz_collision(estar: float, alpha: float, effective_mass: float, effective_radius: float,
                    speed: float) -> tuple[float, float]:
    """(contact time, restitution) of a head-on collision, integrated."""
    k = 4.0 / 3.0 * math.sqrt(effective_radius) * estar
    t_scale = HERTZ_TIME_FACTOR * (effective_mass**2 / (effective_radius * estar**2 * speed)) ** 0.2

    def rhs(_t, state):
        overlap, rate = state
        d = max(overlap, 0.0)
        force = k * d**1.5 + alpha * math.sqrt(effective_mass * k) * d**0.25 * rate
        return [rate, -force / effective_mass]

    def separated(_t, state):
        return state[0]
    separated.terminal, separated.direction = True, -1

    sol = solve_ivp(rhs, (0.0, 10 * t_scale), [0.0, speed], events=separated, rtol=1e-10, atol=1e-16,
                    max_step=t_scale / 200, first_step=t_scale * 1e-6)
    if not sol.t_events[0].size:
        raise RuntimeError("the particles did not separate (damping too strong)")
    return float(sol.t_events[0][0]), float(-sol.y_events[0][0][1] / speed)


def alpha_for_restitution(restitution: float) -> float:
    """OpenFOAM's damping coefficient alpha giving this restitution (0 < e < 1)."""
    if not 0.0 < restitution < 1.0:
        raise ValueError(f"restitution must lie in (0, 1), got {restitution}")
    # e(alpha) does not depend on the material or speed: take unit values.
    return brentq(lambda a: hertz_collision(1.0, a, 1.0, 1.0, 1.0)[1] - restitution, 1e-6, 1.0, xtol=1e-12)


def matched_parameters(contact_time: float, mass: float, diameter: float, restitution: float,
                       poisson: float, speed: float) -> dict:
    """youngsModulus and alpha of pairSpringSliderDashpot matching a LIGGGHTS contact of
    two equal particles (effective mass m/2, radius d/4) at relative speed `speed`."""
    estar = estar_for_contact_time(contact_time, mass / 2, diameter / 4, speed)
    return {"youngs_modulus": youngs_modulus(estar, poisson), "alpha": alpha_for_restitution(restitution),
            "estar": estar}

