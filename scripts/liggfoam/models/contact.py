"""Contact parameters of the linear spring-dashpot model (physics.md 3.4) for
LIGGGHTS's ``model hooke/stiffness``.

For a linear spring k and dashpot c between effective mass m_eff,
m_eff x'' + c x' + k x = 0, the normal restitution coefficient is
e = exp(-pi zeta / sqrt(1 - zeta^2)) with zeta = c / (2 sqrt(k m_eff)), so

    zeta = -ln e / sqrt(pi^2 + ln^2 e),   c = 2 zeta sqrt(k m_eff).

``hooke/stiffness`` multiplies its (non-absolute) ``gamman`` by the pair's
m_eff (m/2 between equal particles, m against a wall), so the value to give
it is gamman = c / m_eff = 2 zeta sqrt(k / m_eff): one value per type pair,
which is why walls get their own atom type.
"""

from __future__ import annotations

import math


def damping_ratio(restitution: float) -> float:
    """zeta of a linear spring-dashpot with this normal restitution (0 < e <= 1)."""
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution must lie in (0, 1], got {restitution}")
    log_e = math.log(restitution)
    return -log_e / math.sqrt(math.pi**2 + log_e**2)


def hooke_gamma(restitution: float, stiffness: float, effective_mass: float) -> float:
    """``gamman`` of ``hooke/stiffness`` [1/s] (damping per unit effective mass)."""
    return 2.0 * damping_ratio(restitution) * math.sqrt(stiffness / effective_mass)


def contact_time(stiffness: float, effective_mass: float, restitution: float = 1.0) -> float:
    """Duration of a normal contact: pi / (omega_0 sqrt(1 - zeta^2))."""
    zeta = damping_ratio(restitution)
    return math.pi / (math.sqrt(stiffness / effective_mass) * math.sqrt(1.0 - zeta**2))


def sphere_mass(diameter: float, density: float) -> float:
    return density * math.pi * diameter**3 / 6.0
