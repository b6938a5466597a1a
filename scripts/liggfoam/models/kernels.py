"""Reference kernels: every formula of physics.md, in numpy, readable and exact.

The toolkit's C++ kernels (LIGGGHTS styles, pcddFoam) and a user's in-house
kernels are checked against these (the drag family is in drag.py); post-processing uses them to evaluate
PAF on any grid. Arrays in, arrays out, SI units, no Python loops over
particles.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

#: 2 / sqrt(pi sqrt(3)) of the 2D-to-3D porosity conversion (physics.md 3.1).
EPS_2D_TO_3D = 2.0 / np.sqrt(np.pi * np.sqrt(3.0))
#: Minimum porosity eps_mf (physics.md 1).
EPS_MIN = 0.45
#: vdW cut-off distance H0 (physics.md 1).
H0 = 0.4e-9


# --- PAF: exact disc-rectangle intersection (physics.md 3.1) -------------------

def _chord_primitive(x, radius):
    """S(x) = integral of sqrt(R^2 - t^2) dt from 0 to x, for |x| <= R."""
    ratio = np.clip(x / radius, -1.0, 1.0)
    return 0.5 * (x * np.sqrt(np.maximum(radius * radius - x * x, 0.0))
                  + radius * radius * np.arcsin(ratio))


def disc_quadrant_area(u, v, radius):
    """Area of the disc of ``radius`` centred at the origin with x <= u and y <= v.

    Closed form: the area is the integral over x of the disc's vertical chord
    cut at y = v. The line y = v meets the circle at x = +-w, w = sqrt(R^2 - v^2);
    for |x| < w the chord runs from -sqrt(R^2 - x^2) to v, for |x| > w it is the
    whole chord when v >= 0 and empty when v < 0. Every case (disc left of,
    right of, below, above, across the corner) is this one expression.
    """
    u, v, radius = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float),
                                       np.asarray(radius, float))
    uc = np.clip(u, -radius, radius)
    w = np.sqrt(np.maximum(radius * radius - v * v, 0.0))
    w = np.where(np.abs(v) >= radius, 0.0, w)
    vc = np.clip(v, -radius, radius)
    full_outside = (v >= 0.0).astype(float)  # |x| > w: whole chord if v >= 0

    left = np.clip(uc, -radius, -w)
    middle = np.clip(uc, -w, w)
    right = np.clip(uc, w, radius)
    s = _chord_primitive
    area = (full_outside * 2.0 * (s(left, radius) - s(-radius, radius))
            + vc * (middle + w) + s(middle, radius) - s(-w, radius)
            + full_outside * 2.0 * (s(right, radius) - s(w, radius)))
    # v >= R: the quadrant holds the whole part of the disc left of u.
    return np.where(v >= radius, 2.0 * (s(uc, radius) - s(-radius, radius)), area)


def disc_rectangle_area(cx, cy, radius, x0, x1, y0, y1):
    """Exact area of disc (cx, cy, radius) intersected with [x0, x1] x [y0, y1]
    (broadcasting), by inclusion-exclusion of four quadrant areas."""
    def q(x, y):
        return disc_quadrant_area(x - cx, y - cy, radius)
    return q(x1, y1) - q(x0, y1) - q(x1, y0) + q(x0, y0)


def paf_solid_fraction(x, y, radius, x_edges, y_edges, weights=None, periodic=False):
    """Solid area fraction of every cell of a rectilinear grid, shape (nx, ny).

    physics.md 3.1: the sum over particles of the exact area of each disc inside
    the cell, divided by the cell area. Discs crossing the domain boundary
    count only their part inside it; ``periodic`` (a periodic riser): the
    part beyond the top or bottom edge comes in at the other (each disc and
    its image one period away, both clipped). ``radius`` is a scalar or per
    particle; ``weights`` (per particle, default 1) scale each disc's area (a
    volume coming in or going out: :class:`VolumeRamps`).
    """
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    radius = np.broadcast_to(np.asarray(radius, float), x.shape)
    if periodic and x.size:
        y0, y1 = float(y_edges[0]), float(y_edges[-1])
        period = y1 - y0
        y = y0 + np.mod(y - y0, period)
        w = np.ones_like(x) if weights is None else np.broadcast_to(np.asarray(weights, float), x.shape)
        low, high = y - radius < y0, y + radius > y1
        x = np.concatenate([x, x[low], x[high]])
        y = np.concatenate([y, y[low] + period, y[high] - period])
        radius = np.concatenate([radius, radius[low], radius[high]])
        weights = np.concatenate([w, w[low], w[high]])
    xe = np.asarray(x_edges, float)
    ye = np.asarray(y_edges, float)
    nx, ny = xe.size - 1, ye.size - 1
    solid = np.zeros((nx, ny))
    if x.size == 0:
        return solid

    # Cells each disc can touch: index ranges of its bounding box, clipped to
    # the grid; a fixed window (the widest span) keeps everything vectorised.
    ix0 = np.clip(np.searchsorted(xe, x - radius, side="right") - 1, 0, nx - 1)
    ix1 = np.clip(np.searchsorted(xe, x + radius, side="left") - 1, 0, nx - 1)
    iy0 = np.clip(np.searchsorted(ye, y - radius, side="right") - 1, 0, ny - 1)
    iy1 = np.clip(np.searchsorted(ye, y + radius, side="left") - 1, 0, ny - 1)
    span_x = int((ix1 - ix0).max()) + 1
    span_y = int((iy1 - iy0).max()) + 1

    # Window cells past a particle's own range (or past the grid) get edges
    # clipped to the grid end: zero width, zero area, and masked out anyway.
    ix = ix0[:, None] + np.arange(span_x)[None, :]          # (n, span_x)
    iy = iy0[:, None] + np.arange(span_y)[None, :]          # (n, span_y)
    mask = (ix <= ix1[:, None])[:, :, None] & (iy <= iy1[:, None])[:, None, :]
    ex = xe[np.minimum(ix0[:, None] + np.arange(span_x + 1)[None, :], nx)]
    ey = ye[np.minimum(iy0[:, None] + np.arange(span_y + 1)[None, :], ny)]

    # Quadrant areas at the window's edges, then differences: (n, span_x, span_y).
    quad = disc_quadrant_area(ex[:, :, None] - x[:, None, None],
                              ey[:, None, :] - y[:, None, None],
                              radius[:, None, None])
    area = quad[:, 1:, 1:] - quad[:, :-1, 1:] - quad[:, 1:, :-1] + quad[:, :-1, :-1]

    if weights is not None:
        area = area * np.broadcast_to(np.asarray(weights, float), x.shape)[:, None, None]
    flat = (np.minimum(ix, nx - 1)[:, :, None] * ny + np.minimum(iy, ny - 1)[:, None, :])[mask]
    solid_area = np.bincount(flat, weights=area[mask], minlength=nx * ny).reshape(nx, ny)
    cell_area = np.diff(xe)[:, None] * np.diff(ye)[None, :]
    return solid_area / cell_area


def ramp_weight(age, steps):
    """Volume weight of a particle `age` exchanges after it appeared, brought
    in over `steps` exchanges: (1 - cos(pi age / steps)) / 2, 1 from `steps`
    on (and always with steps = 0). A removed particle fades with
    ramp_weight(steps - k) at the k-th exchange after it left."""
    age = np.asarray(age, float)
    if steps <= 0:
        return np.ones_like(age)
    return np.where(age >= steps, 1.0, 0.5 * (1.0 - np.cos(np.pi * np.minimum(age, steps) / steps)))


class VolumeRamps:
    """The fed and removed particles' volumes as the gas sees them (physics.md
    3.3: no volume pulse in the continuity equation), the reference of
    pcddFoam's volumeRampSteps. Call :meth:`update` once per exchange with
    that exchange's particles (ids increasing); it returns the discs of the
    voidage: the particles and the removed ones still fading out, and the
    weight of each."""

    def __init__(self, steps: int = 50):
        self.steps = int(steps)
        self.ids = None                     # the previous exchange's
        self.age = np.zeros(0, int)
        self.last = np.zeros((0, 3))        # x, y, radius of the previous exchange's particles
        self.fading = np.zeros((0, 3))
        self.fading_age = np.zeros(0, int)

    def update(self, ids, x, y, radius):
        ids = np.asarray(ids, np.int64)
        discs = np.column_stack([np.asarray(x, float), np.asarray(y, float),
                                 np.broadcast_to(np.asarray(radius, float), ids.shape)])
        keep = self.fading_age + 1 < self.steps
        self.fading, self.fading_age = self.fading[keep], self.fading_age[keep] + 1
        if self.ids is None:
            age = np.full(ids.size, self.steps)
        else:
            old = np.searchsorted(self.ids, ids)
            found = (old < self.ids.size) & (self.ids[np.minimum(old, self.ids.size - 1)] == ids)
            age = np.where(found, np.minimum(self.age[np.minimum(old, self.ids.size - 1)] + 1, self.steps), 0)
            gone = ~np.isin(self.ids, ids)
            if self.steps > 1 and gone.any():
                self.fading = np.vstack([self.fading, self.last[gone]])
                self.fading_age = np.concatenate([self.fading_age, np.ones(gone.sum(), int)])
        self.ids, self.age, self.last = ids, age, discs
        weights = np.concatenate([ramp_weight(age, self.steps), ramp_weight(self.steps - self.fading_age, self.steps)])
        return np.vstack([discs, self.fading]), weights


def eps3d_from_eps2d(eps2d, eps_min=EPS_MIN):
    """physics.md 3.1: eps_3D = 1 - 2/sqrt(pi sqrt 3) (1 - eps_2D)^1.5, bounded below by eps_min."""
    solid2d = np.clip(1.0 - np.asarray(eps2d, float), 0.0, None)
    return np.maximum(1.0 - EPS_2D_TO_3D * solid2d**1.5, eps_min)


def pseudo_2d_weight(eps3d, eps2d=None):
    """physics.md 3.2b: the number of 3D particles a particle of the slab stands
    for in its cell, (1 - eps_3D) / ((2/3)(1 - eps_2D)); without eps_2D from
    eps_3D by the inverse of 3.1, 1.5 c^(2/3) (1 - eps_3D)^(1/3) with
    c = 2 / sqrt(pi sqrt 3) (the same where eps_3D is above its bound; at the
    bound eps_min it is the bound's). 0 where the cell holds no solid."""
    eps3d = np.asarray(eps3d, float)
    solid3d = np.clip(1.0 - eps3d, 0.0, None)
    if eps2d is None:
        return 1.5 * EPS_2D_TO_3D ** (2.0 / 3.0) * np.cbrt(solid3d)
    slab = (2.0 / 3.0) * (1.0 - np.asarray(eps2d, float))
    return np.where(slab > 0.0, solid3d / np.where(slab > 0.0, slab, 1.0), 0.0)


# --- PCDD: SPH kernel, local porosity (physics.md 3.2) ---------------------------

def morris_quintic_2d(r, h, derivative=0):
    """Quintic spline kernel of Morris (1996), 2D normalisation, support 3h.

    ``derivative`` = 0, 1 or 2 returns W, dW/dr or d2W/dr2.
    """
    if derivative not in (0, 1, 2):
        raise ValueError("derivative must be 0, 1 or 2")
    q = np.abs(np.asarray(r, float)) / h
    # d^k/dq^k of (a - q)^5 is (-1)^k 5!/(5-k)! (a - q)^(5-k).
    coeff = {0: 1.0, 1: -5.0, 2: 20.0}[derivative]
    power = 5 - derivative
    total = np.zeros_like(q)
    for a, weight in ((3.0, 1.0), (2.0, -6.0), (1.0, 15.0)):
        total += weight * np.where(q < a, (a - q) ** power, 0.0)
    return 7.0 / (478.0 * np.pi * h * h) * coeff * total / h**derivative


MIRRORS = ("walls", "walls+bottom", "none")


def mirror_images(x, y, h, width, mirror="walls"):
    """The virtual particles of physics.md 3.2: the mirror image across each side
    wall (x = 0, x = width) of every particle within the kernel's reach 3h of
    it; with ``walls+bottom`` also across y = 0 (and, at the corners, the
    image of that image). Returns (ix, iy, source index)."""
    if mirror not in MIRRORS:
        raise ValueError(f"unknown mirror {mirror!r}; known: {', '.join(MIRRORS)}")
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    index = np.arange(x.size)
    reach = 3.0 * h
    if mirror == "none":
        return np.zeros(0), np.zeros(0), np.zeros(0, int)
    left, right = x < reach, width - x < reach
    parts = [(-x[left], y[left], index[left]), (2 * width - x[right], y[right], index[right])]
    if mirror == "walls+bottom":
        bottom = y < reach
        parts += [(x[bottom], -y[bottom], index[bottom]),
                  (-x[bottom & left], -y[bottom & left], index[bottom & left]),
                  (2 * width - x[bottom & right], -y[bottom & right], index[bottom & right])]
    return tuple(np.concatenate(c) for c in zip(*parts))


def periodic_images(x, y, h, period, width=None, mirror="none"):
    """A periodic riser's particles seen across its seam (physics.md 2, "A
    developed riser"): every particle within the kernel's reach 3h of y = 0
    one ``period`` up, every one within it of y = period one period down, and
    (``mirror``) the mirror images of those across the side walls. Returns
    (ix, iy, source index)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    index = np.arange(x.size)
    reach = 3.0 * h
    low, high = y < reach, period - y < reach
    ix = np.concatenate([x[low], x[high]])
    iy = np.concatenate([y[low] + period, y[high] - period])
    source = np.concatenate([index[low], index[high]])
    if mirror != "none":
        mx, my, k = mirror_images(ix, iy, h, width, "walls")
        ix, iy, source = np.concatenate([ix, mx]), np.concatenate([iy, my]), np.concatenate([source, source[k]])
    return ix, iy, source


def _add_image_terms(sums, points, ix, iy, h):
    """The kernel terms of images (ix, iy) at each particle within their reach."""
    if not ix.size:
        return
    near = cKDTree(np.column_stack([ix, iy])).query_ball_point(points, 3.0 * h)
    for i, images in enumerate(near):  # few images per particle, only near the walls or the seam
        if images:
            r = np.hypot(ix[images] - points[i, 0], iy[images] - points[i, 1])
            sums[i] += morris_quintic_2d(r, h).sum()


def _kernel_sums(x, y, h, width=None, mirror="none", period=None):
    """sum_j W(|r_i - r_j|, h) for every particle i, the self term included,
    and (``mirror``, needs ``width``) the virtual particles' terms; with a
    ``period`` (a periodic riser) also the terms of the particles across the
    seam (:func:`periodic_images`)."""
    points = np.column_stack([np.asarray(x, float), np.asarray(y, float)])
    n = len(points)
    sums = np.full(n, float(morris_quintic_2d(0.0, h)))
    if n > 1:
        pairs = cKDTree(points).query_pairs(3.0 * h, output_type="ndarray")
        if len(pairs):
            r = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
            w = morris_quintic_2d(r, h)
            sums += np.bincount(pairs[:, 0], weights=w, minlength=n)
            sums += np.bincount(pairs[:, 1], weights=w, minlength=n)
    if mirror != "none" and n:
        ix, iy, _ = mirror_images(points[:, 0], points[:, 1], h, width, mirror)
        _add_image_terms(sums, points, ix, iy, h)
    if period is not None and n:
        ix, iy, _ = periodic_images(points[:, 0], points[:, 1], h, period, width, mirror)
        _add_image_terms(sums, points, ix, iy, h)
    return sums


def total_solid_fraction(n, d_p, domain_width, domain_height):
    """eps_ts = N (pi d_p^3 / 6) / (D L d_p) of physics.md 3.2."""
    return n * (np.pi * d_p**3 / 6.0) / (domain_width * domain_height * d_p)


def pcdd_lambda(x, y, d_p, h, domain_width, domain_height, mirror="none", periodic=False):
    """Calibration of physics.md 3.2: lambda such that the mean over the N particles
    of lambda sum_j W pi d_p^2 / 6 is the bed's total solid fraction eps_ts
    (the sums with the virtual particles of ``mirror``; ``periodic``: the
    domain's height is a period)."""
    n = np.asarray(x).size
    eps_ts = total_solid_fraction(n, d_p, domain_width, domain_height)
    sums = _kernel_sums(x, y, h, domain_width, mirror, domain_height if periodic else None)
    return 6.0 * n * eps_ts / (np.pi * d_p * d_p * sums.sum())


def pcdd_porosity(x, y, d_p, h, lam, eps_min=EPS_MIN, width=None, mirror="none", period=None):
    """eps_i = 1 - lambda sum_j W(r_ij, h) pi d_p^2 / 6, bounded to [eps_min, 1];
    the sum over the real particles and the virtual ones of ``mirror``
    (across the walls x = 0 and x = ``width``) and, with a ``period`` (a
    periodic riser of that height), those across its seam."""
    solid = lam * _kernel_sums(x, y, h, width, mirror, period) * np.pi * d_p * d_p / 6.0
    return np.clip(1.0 - solid, eps_min, 1.0)


# --- Particle-gas coupling weights (physics.md 3.3) ------------------------------

def _cell_weights(x, y, xe, ye, cells, weights):
    """The cell holding the centre, weight 1."""
    nx, ny = xe.size - 1, ye.size - 1
    i = np.clip(np.searchsorted(xe, x, side="right") - 1, 0, nx - 1)
    j = np.clip(np.searchsorted(ye, y, side="right") - 1, 0, ny - 1)
    cells[:, 0], weights[:, 0] = i + nx * j, 1.0


def _bilinear_weights(x, y, xe, ye, cells, weights):
    """The four cell centres around the particle, bilinear weights, constant
    beyond the outermost centres."""
    nx = xe.size - 1
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])

    def bracket(centres, v):
        k = np.clip(np.searchsorted(centres, v, side="right") - 1, 0, max(centres.size - 2, 0))
        k1 = np.minimum(k + 1, centres.size - 1)
        span = np.where(k1 > k, centres[k1] - centres[k], 1.0)
        t = np.where(k1 > k, np.clip((v - centres[k]) / span, 0.0, 1.0), 0.0)
        return k, k1, t

    i0, i1, tx = bracket(xc, x)
    j0, j1, ty = bracket(yc, y)
    cells[:] = np.column_stack([i0 + nx * j0, i1 + nx * j0, i0 + nx * j1, i1 + nx * j1])
    weights[:] = np.column_stack([(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty])


#: The coupling-weight schemes by name (pcddFoam's couplingWeights family,
#: one class each): each fills the (n, 4) cells and weights of the particles.
COUPLING_WEIGHTS = {"cell": _cell_weights, "bilinear": _bilinear_weights}


def coupling_weights(x, y, x_edges, y_edges, scheme="cell"):
    """The cells a particle exchanges momentum with and their weights, shape
    (n, 4) each, by the scheme of COUPLING_WEIGHTS (unused places weight 0).
    The gas value at a particle is sum_k w_k value[cell_k]; its reaction
    goes to the same cells, w_k F / V_cell each. Cells are numbered i + nx j."""
    if scheme not in COUPLING_WEIGHTS:
        raise ValueError(f"unknown scheme {scheme!r}; known: {', '.join(COUPLING_WEIGHTS)}")
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    cells = np.zeros((x.size, 4), int)
    weights = np.zeros((x.size, 4))
    COUPLING_WEIGHTS[scheme](x, y, np.asarray(x_edges, float), np.asarray(y_edges, float), cells, weights)
    return cells, weights


# --- van der Waals (physics.md 3.4) ----------------------------------------------

def vdw_force(gap, hamaker, d_p, h0=H0, wall=False, cutoff=None):
    """Magnitude of the van der Waals attraction H_a d_p / (24 max(s, H0)^2);
    twice that against a wall; zero where the gap is at or beyond ``cutoff``."""
    gap = np.asarray(gap, float)
    force = hamaker * d_p / (24.0 * np.maximum(gap, h0) ** 2)
    if wall:
        force = 2.0 * force
    if cutoff is not None:
        force = np.where(gap < cutoff, force, 0.0)
    return force


# --- Correlations (physics.md 4) ---------------------------------------------------

def saturated_flux(u0, d_p, rho_p, rho_g, mu_g, g=9.81):
    """Saturated carrying capacity G_s* [kg/(m2 s)]:
    G_s* d_p / mu_g = 0.125 Fr^1.85 Ar^0.63 ((rho_p - rho_g)/rho_g)^-0.44."""
    froude = np.asarray(u0, float) / np.sqrt(g * d_p)
    archimedes = rho_g * (rho_p - rho_g) * g * d_p**3 / mu_g**2
    return (0.125 * froude**1.85 * archimedes**0.63
            * ((rho_p - rho_g) / rho_g) ** -0.44 * mu_g / d_p)


def radial_porosity(r, eps_bar):
    """eps(r) from (eps_bar^0.4 - eps) / (eps_bar^0.4 - eps_bar) = 4 r^6,
    r = (x - D/2) / (D/2) in [-1, 1]."""
    top = eps_bar**0.4
    return top - 4.0 * np.asarray(r, float) ** 6 * (top - eps_bar)


# --- Initial state ---------------------------------------------------------------

def lattice_packing(n, width, height, d_p):
    """n disc centres on a rectangular lattice over [0, width] x [0, height]:
    columns = round(sqrt(n width / height)), as many rows as n needs, each
    centre in the middle of its lattice cell, filled row by row from the
    bottom (a full lattice when n is columns x rows: the homogeneous
    suspension). Raises if neighbours would overlap."""
    columns = max(1, round(math.sqrt(n * width / height)))
    rows = -(-n // columns)
    sx, sy = width / columns, height / rows
    if min(sx, sy) < d_p:
        raise ValueError(f"a lattice of {n} discs of {d_p} m in {width} x {height} m overlaps "
                         f"(spacing {min(sx, sy):.3g} m)")
    k = np.arange(n)
    return (k % columns + 0.5) * sx, (k // columns + 0.5) * sy


def random_packing(n, width, height, d_p, seed, margin=0.0, batch=None):
    """Reproducible random non-overlapping disc centres in [0, width] x [0, height].

    Random sequential addition in batches: candidates uniform in the region
    where the disc (plus ``margin``) lies inside the riser; a candidate is kept
    if it is at least d_p from every kept centre and from every earlier
    candidate of its batch. Returns (x, y), each of length n; raises if the
    riser cannot take n discs within a bounded number of batches.
    """
    rng = np.random.default_rng(seed)
    lo = 0.5 * d_p + margin
    if width <= 2 * lo or height <= 2 * lo:
        raise ValueError("the riser is narrower than one disc plus margins")
    kept = np.empty((0, 2))
    batch = batch or max(64, n // 4)
    for _ in range(10_000):
        need = n - len(kept)
        if need <= 0:
            break
        cand = np.column_stack([rng.uniform(lo, width - lo, batch),
                                rng.uniform(lo, height - lo, batch)])
        ok = np.ones(batch, bool)
        if len(kept):
            dist, _ = cKDTree(kept).query(cand, k=1)
            ok &= dist >= d_p
        clash = cKDTree(cand).query_pairs(d_p, output_type="ndarray")
        if len(clash):
            ok[clash.max(axis=1)] = False  # the later of two clashing candidates goes
        kept = np.vstack([kept, cand[ok][:need]])
    if len(kept) < n:
        raise ValueError(f"could place only {len(kept)} of {n} discs of {d_p} m "
                         f"in {width} x {height} m")
    return kept[:, 0].copy(), kept[:, 1].copy()
