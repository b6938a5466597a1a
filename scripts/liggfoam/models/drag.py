"""The drag family (physics.md 3.2 and 3.2a): reference kernels of every law
and correction, written from the papers, and the table of their names and
parameters that the case keys, `liggfoam keys` and the tests read.

A drag choice is a law x the porosity it is evaluated at (the particle's
PCDD eps_i or its cell's eps_3D) x a correction factor H on the law. The
LIGGGHTS plugin holds its own implementation (liggghts_plugin/src/drag_*.cpp);
tests compare the two lists of names and parameters and their values.

Every law returns the drag alone (the particle's -V_p grad p is apart), as
a vector per particle, in N. Arrays in, arrays out, SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np


# --- single-sphere coefficients ---------------------------------------------------

def schiller_naumann(re):
    """C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above (Re > 0)."""
    re = np.asarray(re, float)
    return np.where(re < 1000.0, 24.0 / re * (1.0 + 0.15 * re**0.687), 0.44)


def _positive(speed):
    """The speed where it is > 0, 1 elsewhere (the force there is zero anyway)."""
    return np.where(speed > 0.0, speed, 1.0)


# --- the laws: magnitude of F / |u - v| ----------------------------------------------

def study_law(speed, eps, d_p, rho_g, mu_g):
    """The study's printed law (physics.md 3.2):
    F = pi/8 d_p^2 C rho |u-v| (u-v) eps^2,
    C = 24 mu eps^-3.7 / (rho |u-v| d_p) + 3.6 mu^0.313 eps^-4.387 / (rho |u-v| d_p)^0.313."""
    speed = _positive(speed)
    re_p = rho_g * speed * d_p / mu_g
    c = 24.0 * eps**-3.7 / re_p + 3.6 * eps**-4.387 / re_p**0.313
    return np.pi / 8.0 * d_p**2 * c * rho_g * speed * eps**2


def wen_yu_law(speed, eps, d_p, rho_g, mu_g):
    """Wen & Yu (1966), the drag alone (the form of Gidaspow's beta, eps^-2.65):
    the isolated sphere's drag at the superficial slip times eps^-3.65,
    F = pi/8 d_p^2 C_d rho eps^2 |u-v| (u-v) eps^-3.65, C_d of Schiller-Naumann
    at Re = eps rho |u-v| d_p / mu. With the particle's -V_p grad p applied
    apart, a homogeneous suspension feels F / eps in all, Wen & Yu's eps^-4.65."""
    return _wen_yu(speed, eps, d_p, rho_g, mu_g, 3.65)


def wen_yu_total_law(speed, eps, d_p, rho_g, mu_g):
    """Wen & Yu's whole fluid-particle force, eps^-4.7 on the superficial slip
    (their Richardson-Zaki exponent), as the older names pcdd-wenyu and
    wenyu-cell apply it: used as the drag beside the particle's own
    -V_p grad p, it counts the pressure's share twice (1 / eps^1.05 times
    ``wen_yu_law``; twice Ergun's in a packed bed)."""
    return _wen_yu(speed, eps, d_p, rho_g, mu_g, 4.7)


def _wen_yu(speed, eps, d_p, rho_g, mu_g, exponent):
    """pi/8 d_p^2 C_d rho eps^2 |u-v| eps^-exponent, C_d of Schiller-Naumann at Re = eps rho |u-v| d_p / mu."""
    speed = _positive(speed)
    cd = schiller_naumann(eps * rho_g * speed * d_p / mu_g)
    return np.pi / 8.0 * d_p**2 * cd * rho_g * eps**2 * speed * eps**-exponent


#: Porosity below which Gidaspow's law is Ergun's, above it Wen & Yu's.
GIDASPOW_ERGUN_BELOW = 0.8


def gidaspow_law(speed, eps, d_p, rho_g, mu_g):
    """Gidaspow (1994), the drag alone beta V_p / (1 - eps): below eps = 0.8
    Ergun, beta = 150 (1-eps)^2 mu / (eps d^2) + 1.75 (1-eps) rho |u-v| / d;
    above it beta = 3/4 C_d eps (1-eps) rho |u-v| eps^-2.65 / d (C_d of
    Re = eps rho |u-v| d / mu). In a packed bed its pressure drop is Ergun's."""
    speed = _positive(speed)
    volume = np.pi * d_p**3 / 6.0
    # beta / (1 - eps) of each branch, so that eps = 1 needs no division
    ergun = 150.0 * (1.0 - eps) * mu_g / (eps * d_p**2) + 1.75 * rho_g * speed / d_p
    wen_yu = 0.75 * schiller_naumann(eps * rho_g * speed * d_p / mu_g) * eps * rho_g * speed * eps**-2.65 / d_p
    return volume * np.where(eps < GIDASPOW_ERGUN_BELOW, ergun, wen_yu)


def di_felice_law(speed, eps, d_p, rho_g, mu_g):
    """Di Felice (Int. J. Multiphase Flow 20 (1994) 153): F = F_0 eps^-chi, F_0 the
    isolated sphere's drag at the superficial slip, pi/8 d_p^2 C_d0 rho eps^2 |u-v|^2,
    C_d0 = (0.63 + 4.8 / sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
    Re = eps rho |u-v| d_p / mu."""
    speed = _positive(speed)
    re = eps * rho_g * speed * d_p / mu_g
    chi = 3.7 - 0.65 * np.exp(-((1.5 - np.log10(re)) ** 2) / 2.0)
    cd0 = (0.63 + 4.8 / np.sqrt(re)) ** 2
    return np.pi / 8.0 * d_p**2 * cd0 * rho_g * eps**2 * speed * eps**-chi


def beetstra_law(speed, eps, d_p, rho_g, mu_g):
    """Beetstra, van der Hoef and Kuipers (AIChE J. 53 (2007) 489), monodisperse:
    F = 3 pi mu d_p U_s F(phi, Re), U_s = eps (u - v) the superficial slip,
    phi = 1 - eps, Re = rho |U_s| d_p / mu,
    F = 10 phi / (1-phi)^2 + (1-phi)^2 (1 + 1.5 sqrt(phi))
        + 0.413 Re / (24 (1-phi)^2) [1/(1-phi) + 3 phi (1-phi) + 8.4 Re^-0.343]
          / [1 + 10^(3 phi) Re^-(1 + 4 phi)/2]."""
    speed = _positive(speed)
    phi = 1.0 - eps
    re = rho_g * eps * speed * d_p / mu_g
    f_low = 10.0 * phi / (1.0 - phi) ** 2 + (1.0 - phi) ** 2 * (1.0 + 1.5 * np.sqrt(phi))
    f_inertial = (0.413 * re / (24.0 * (1.0 - phi) ** 2)
                  * (1.0 / (1.0 - phi) + 3.0 * phi * (1.0 - phi) + 8.4 * re**-0.343)
                  / (1.0 + 10.0 ** (3.0 * phi) * re ** (-(1.0 + 4.0 * phi) / 2.0)))
    return 3.0 * np.pi * mu_g * d_p * eps * (f_low + f_inertial)


# --- the corrections: H(eps) ------------------------------------------------------------

#: Porosity at and below which EMMS leaves the drag to the law (Yang et al. use Ergun there).
EMMS_FROM = 0.74


def emms_omega(eps):
    """Yang, Wang, Ge and Li (Chem. Eng. J. 96 (2003) 71-80), omega(eps) in place
    of Wen & Yu's eps^-2.65, for eps > 0.74 (published coefficients):
    0.74 < eps <= 0.82: -0.5760 + 0.0214 / (4 (eps - 0.7463)^2 + 0.0044);
    0.82 < eps <= 0.97: -0.0101 + 0.0038 / (4 (eps - 0.7789)^2 + 0.0040);
    eps > 0.97: -31.8295 + 32.8295 eps."""
    eps = np.asarray(eps, float)
    first = -0.5760 + 0.0214 / (4.0 * (eps - 0.7463) ** 2 + 0.0044)
    second = -0.0101 + 0.0038 / (4.0 * (eps - 0.7789) ** 2 + 0.0040)
    third = -31.8295 + 32.8295 * eps
    return np.where(eps <= 0.82, first, np.where(eps <= 0.97, second, third))


def emms_correction(eps):
    """EMMS as a factor on another law: omega(eps) eps^2.65 above eps = 0.74, 1 at and below."""
    eps = np.asarray(eps, float)
    return np.where(eps <= EMMS_FROM, 1.0, emms_omega(eps) * eps**2.65)


def igci_h(phi):
    """h(phi) of the filtered drag (Igci and Sundaresan 2011; Igci et al. 2012)."""
    phi = np.asarray(phi, float)
    safe = np.maximum(phi, 1e-300)
    pieces = [
        (phi < 0.0012, 2.7 * safe**0.234),
        (phi < 0.014, -0.019 * safe**-0.455 + 0.963),
        (phi < 0.25, 0.868 * np.exp(-0.38 * phi) - 0.176 * np.exp(-119.2 * phi)),
        (phi < 0.455, -4.59e-5 * np.exp(19.75 * phi) + 0.852 * np.exp(-0.268 * phi)),
        (phi <= 0.59, (phi - 0.59) * (-1501.0 * phi**3 + 2203.0 * phi**2 - 1054.0 * phi + 162.0)),
    ]
    return np.select([c for c, _ in pieces], [v for _, v in pieces], default=0.0)


def filtered_correction(eps, filter_size, terminal_velocity, gravity):
    """Filtered drag (Igci, Pannala, Benyahia and Sundaresan, Ind. Eng. Chem. Res.
    51 (2012) 2094, after Igci and Sundaresan, ibid. 50 (2011) 13190):
    H = 1 - f h(phi) g(phi), phi = 1 - eps, f = D^1.6 / (D^1.6 + 0.4) of the
    dimensionless filter size D = filter_size g / v_t^2, and
    g = phi^0.24 (1.48 + exp(-18 phi)) below phi = 0.18, 1 above."""
    phi = np.maximum(1.0 - np.asarray(eps, float), 0.0)
    size = filter_size * gravity / terminal_velocity**2
    f = size**1.6 / (size**1.6 + 0.4)
    g = np.where(phi < 0.18, np.maximum(phi, 0.0) ** 0.24 * (1.48 + np.exp(-18.0 * phi)), 1.0)
    return 1.0 - f * igci_h(phi) * g


def stokes_terminal_velocity(d_p, rho_p, rho_g, mu_g, gravity):
    """v_t = g d_p^2 (rho_p - rho_g) / (18 mu): the velocity scale of the filtered drag."""
    return gravity * d_p**2 * (rho_p - rho_g) / (18.0 * mu_g)


# --- the table ------------------------------------------------------------------------

@dataclass(frozen=True)
class Parameter:
    name: str      #: as fix pcdd/drag reads it
    unit: str
    meaning: str
    case_key: str  #: the case keys it comes from (inputs/case.py), comma-separated


@dataclass(frozen=True)
class Law:
    name: str
    meaning: str
    per_slip: Callable  #: (speed, eps, d_p, rho_g, mu_g) -> |F| / |u - v|


@dataclass(frozen=True)
class Correction:
    name: str
    meaning: str
    factor: Callable  #: (eps, **parameters) -> H
    parameters: tuple[Parameter, ...] = field(default=())


LAWS = {law.name: law for law in (
    Law("study", "the study's printed law (PCDD drag, physics.md 3.2)", study_law),
    Law("wen-yu", "Wen & Yu (1966), the drag alone: Schiller-Naumann at the superficial slip times eps^-3.65",
        wen_yu_law),
    Law("wen-yu-total", "Wen & Yu's whole force, eps^-4.7, beside -V_p grad p (the older pcdd-wenyu, wenyu-cell)",
        wen_yu_total_law),
    Law("gidaspow", "Gidaspow (1994): Ergun below eps = 0.8, Wen & Yu above", gidaspow_law),
    Law("di-felice", "Di Felice (1994): eps^-chi(Re)", di_felice_law),
    Law("beetstra", "Beetstra, van der Hoef & Kuipers (2007), from lattice-Boltzmann simulations", beetstra_law),
)}

POROSITIES = {
    "pcdd": "the particle's own eps_i, the SPH sum over its neighbourhood (the study's)",
    "cell": "the PAF eps_3D of the particle's cell",
}

CORRECTIONS = {c.name: c for c in (
    Correction("none", "H = 1", lambda eps: np.ones_like(np.asarray(eps, float))),
    Correction("constant", "H = a constant factor (a sensitivity check)",
               lambda eps, factor: np.full_like(np.asarray(eps, float), factor),
               (Parameter("factor", "-", "the factor H", "drag_correction_factor"),)),
    Correction("emms", "EMMS, Yang et al. (2003): omega(eps) eps^2.65 above eps = 0.74", emms_correction),
    Correction("filtered", "filtered drag, Igci et al. (2012): 1 - f(filter size) h(phi) g(phi)",
               filtered_correction,
               (Parameter("filter_size", "m", "the filter size", "drag_filter_size"),
                Parameter("terminal_velocity", "m/s", "the particles' Stokes terminal velocity v_t",
                          "diameter, density, rho_gas, mu_gas, gravity"),
                Parameter("gravity", "m/s2", "g of D = filter_size g / v_t^2", "gravity"))),
)}

#: The older names of whole choices: (law, porosity), no correction.
ALIASES = {
    "pcdd": ("study", "pcdd"),
    "pcdd-wenyu": ("wen-yu-total", "pcdd"),
    "wenyu-cell": ("wen-yu-total", "cell"),
    "gidaspow-cell": ("gidaspow", "cell"),
}


@dataclass(frozen=True)
class DragChoice:
    """A law x a porosity source x a correction with its parameters."""

    law: str = "study"
    porosity: str = "pcdd"
    correction: str = "none"
    parameters: tuple[tuple[str, float], ...] = ()

    def problems(self) -> list[str]:
        out = []
        if self.law not in LAWS:
            out.append(f"unknown law {self.law!r}; known: {', '.join(LAWS)}")
        if self.porosity not in POROSITIES:
            out.append(f"unknown porosity {self.porosity!r}; known: {', '.join(POROSITIES)}")
        if self.correction not in CORRECTIONS:
            out.append(f"unknown correction {self.correction!r}; known: {', '.join(CORRECTIONS)}")
        else:
            want = {p.name for p in CORRECTIONS[self.correction].parameters}
            if set(dict(self.parameters)) != want:
                out.append(f"correction {self.correction} takes {', '.join(sorted(want)) or 'no parameters'}, "
                           f"got {', '.join(sorted(dict(self.parameters))) or 'none'}")
        return out

    def correction_factor(self, eps):
        return CORRECTIONS[self.correction].factor(eps, **dict(self.parameters))

    def force(self, u, v, eps, d_p, rho_g, mu_g):
        """The drag vectors at porosity ``eps`` (the one this choice's porosity source gives)."""
        slip = np.asarray(u, float) - np.asarray(v, float)
        eps = np.asarray(eps, float)
        speed = np.linalg.norm(slip, axis=-1)
        magnitude = LAWS[self.law].per_slip(speed, eps, d_p, rho_g, mu_g) * self.correction_factor(eps)
        return np.where(speed > 0.0, magnitude, 0.0)[..., None] * slip

    def liggghts_words(self) -> str:
        """The keywords of fix pcdd/drag that select it."""
        words = f"law {self.law} porosity {self.porosity} correction {self.correction}"
        return words + "".join(f" {name} {value!r}" for name, value in self.parameters)


def alias(name: str) -> DragChoice:
    """The choice an older name stands for."""
    if name not in ALIASES:
        raise ValueError(f"unknown drag model {name!r}; known: {', '.join(ALIASES)}")
    law, porosity = ALIASES[name]
    return DragChoice(law, porosity)
