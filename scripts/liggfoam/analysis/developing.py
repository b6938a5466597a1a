"""Where an open riser's solids stop accelerating (post, docs/physics.md 4).

Solids fed back at rest at the bottom are accelerated by the gas over some
length; above it the flow is developed: the solids rise at a steady
velocity and the pressure falls at a uniform gradient that carries their
weight and the walls' hold. From the time-mean cross-section profiles
along the riser (post's axial_profile.csv):

- the solids' outlet velocity, the mean of the rows' velocity over the top
  tenth of the riser;
- the acceleration lengths, the lowest heights above which the rows'
  velocity stays at or above 90 % and 95 % of it (linear between row
  centres);
- the developed pressure gradient, the least-squares slope of the pressure
  over the rows above the 95 % height, against the particles' weight per
  volume there (the slope of the weight above each height), and the
  pressure drop beyond that gradient over the whole riser: the part the
  acceleration (and the denser bottom) takes, beside the solids' momentum
  flux at the outlet (their flux times their outlet velocity); and that
  gradient's standard error over the gas writes.

A riser whose solids reach 95 % of their outlet velocity only in its upper
half is still accelerating at the outlet: it has no developed part, and no
gradient (None).
"""

from __future__ import annotations

import numpy as np

#: The top share of the riser over which the outlet velocity is averaged.
OUTLET_SHARE = 0.1
#: The shares of the outlet velocity whose heights are reported.
REACHED_SHARES = (0.9, 0.95)
#: The least share of the riser above the 95 % height for the flow to count
#: as developed there: solids that reach 95 % of their outlet velocity only
#: in the upper half are still accelerating at the outlet.
MIN_DEVELOPED_SHARE = 0.5


def height_reached(y: np.ndarray, value: np.ndarray, level: float) -> float:
    """The lowest height above which `value` stays at or above `level`:
    linear between the two rows around the last crossing from below; y[0]
    if every row is at or above it, NaN if the top row is below it or no
    row is finite."""
    y, value = np.asarray(y, float), np.asarray(value, float)
    keep = np.isfinite(value)
    y, value = y[keep], value[keep]
    if not y.size or value[-1] < level:
        return float("nan")
    below = np.flatnonzero(value < level)
    if not below.size:
        return float(y[0])
    k = below[-1]  # the last row below the level; k + 1 is above it
    return float(y[k] + (level - value[k]) * (y[k + 1] - y[k]) / (value[k + 1] - value[k]))


def developing_flow(y, solids_vy, pressure, weight_above, solids_flux, height: float,
                    pressure_samples=None) -> dict:
    """The acceleration lengths and the developed gradient from the time-mean
    profiles per cell row: the rows' centre heights y [m], the solids'
    mass-mean vertical velocity [m/s], the gas pressure [Pa], the weight of
    the particles above each row per cross-section [Pa] and the solids' flux
    through each row [kg/(m2 s)]. `pressure_samples` (one row profile per
    gas write, their mean `pressure`): the developed gradient's standard
    error, from the spread of each write's own gradient (the gas pressure of
    a riser swings with the solids' acceleration: a plug launched from the
    bottom moves the whole profile), the writes taken as independent."""
    y, vy = np.asarray(y, float), np.asarray(solids_vy, float)
    p, weight = np.asarray(pressure, float), np.asarray(weight_above, float)
    flux = np.asarray(solids_flux, float)
    top = y >= (1.0 - OUTLET_SHARE) * height
    outlet_vy = float(np.nanmean(vy[top])) if np.isfinite(vy[top]).any() else float("nan")
    reached = {f"{round(100 * s)}": height_reached(y, vy, s * outlet_vy) for s in REACHED_SHARES}
    result = {
        "outlet_share_of_height": OUTLET_SHARE,
        "solids_outlet_vy_m_s": outlet_vy,
        "solids_outlet_flux_kg_m2s": float(np.nanmean(flux[top])) if np.isfinite(flux[top]).any() else float("nan"),
        **{f"height_{k}_percent_m": v for k, v in reached.items()},
        **{f"height_{k}_percent_of_riser": v / height for k, v in reached.items()},
        "developed_from_m": None, "developed_rows": 0,
        "developed_pressure_gradient_Pa_m": None, "developed_weight_per_volume_Pa_m": None,
        "developed_gradient_over_weight": None, "pressure_drop_beyond_developed_gradient_Pa": None,
        "developed_gradient_standard_error_Pa_m": None, "pressure_samples": 0,
    }
    result["solids_momentum_flux_out_Pa"] = result["solids_outlet_flux_kg_m2s"] * outlet_vy
    finite = np.isfinite(p)
    result["pressure_drop_Pa"] = float(p[finite][0] - p[finite][-1]) if finite.sum() >= 2 else float("nan")
    start = reached["95"]
    if np.isfinite(start):
        rows = (y >= start) & finite & np.isfinite(weight)
        if rows.sum() >= 4 and height - start >= MIN_DEVELOPED_SHARE * height:
            gradient = -float(np.polyfit(y[rows], p[rows], 1)[0])
            weight_gradient = -float(np.polyfit(y[rows], weight[rows], 1)[0])
            span = float(y[finite][-1] - y[finite][0])
            result.update({
                "developed_from_m": start, "developed_rows": int(rows.sum()),
                "developed_pressure_gradient_Pa_m": gradient,
                "developed_weight_per_volume_Pa_m": weight_gradient,
                "developed_gradient_over_weight": gradient / weight_gradient if weight_gradient else None,
                "pressure_drop_beyond_developed_gradient_Pa": result["pressure_drop_Pa"] - gradient * span,
            })
            samples = np.atleast_2d(np.asarray(pressure_samples, float)) if pressure_samples is not None else None
            if samples is not None and samples.shape[0] >= 2:
                each = [-float(np.polyfit(y[rows], row[rows], 1)[0]) for row in samples]
                result["developed_gradient_standard_error_Pa_m"] = float(np.std(each, ddof=1) / np.sqrt(len(each)))
                result["pressure_samples"] = len(each)
    return result
