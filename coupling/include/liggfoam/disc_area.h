// Exact area of a disc inside a rectangle, and the particle-area-fraction
// (PAF) field of a uniform grid (physics.md 3.1). Header-only, no dependency:
// used by pcddFoam and its tests. Reference: liggfoam.kernels.paf_solid_fraction
// (the same closed form).
#ifndef LIGGFOAM_DISC_AREA_H
#define LIGGFOAM_DISC_AREA_H

#include <algorithm>
#include <cmath>
#include <vector>

namespace liggfoam {

// S(x) = integral of sqrt(R^2 - t^2) dt from 0 to x, |x| <= R.
inline double chord_primitive(double x, double r) {
  const double ratio = std::clamp(x / r, -1.0, 1.0);
  return 0.5 * (x * std::sqrt(std::max(r * r - x * x, 0.0)) + r * r * std::asin(ratio));
}

// Area of the disc of radius r centred at the origin with x <= u and y <= v:
// the integral over x of the vertical chord cut at y = v. The line y = v
// meets the circle at x = +-w; for |x| < w the chord runs from the bottom of
// the circle to v, for |x| > w it is whole if v >= 0 and empty if v < 0.
inline double disc_quadrant_area(double u, double v, double r) {
  const double uc = std::clamp(u, -r, r);
  if (v >= r) return 2.0 * (chord_primitive(uc, r) - chord_primitive(-r, r));
  if (v <= -r) return 0.0;
  const double w = std::sqrt(std::max(r * r - v * v, 0.0));
  const double outside = v >= 0.0 ? 2.0 : 0.0;
  const double left = std::clamp(uc, -r, -w), middle = std::clamp(uc, -w, w), right = std::clamp(uc, w, r);
  return outside * (chord_primitive(left, r) - chord_primitive(-r, r)) + v * (middle + w) +
         chord_primitive(middle, r) - chord_primitive(-w, r) +
         outside * (chord_primitive(right, r) - chord_primitive(w, r));
}

// Area of disc (cx, cy, r) inside [x0, x1] x [y0, y1].
inline double disc_rectangle_area(double cx, double cy, double r, double x0, double x1, double y0, double y1) {
  return disc_quadrant_area(x1 - cx, y1 - cy, r) - disc_quadrant_area(x0 - cx, y1 - cy, r) -
         disc_quadrant_area(x1 - cx, y0 - cy, r) + disc_quadrant_area(x0 - cx, y0 - cy, r);
}

// A uniform nx x ny grid over [x0, x1] x [y0, y1], cells numbered i + nx j.
// periodic_y: y1 is y0 again (a periodic riser), so that a position beyond
// either end belongs to the cells at the other.
struct UniformGrid {
  int nx, ny;
  double x0, x1, y0, y1;
  bool periodic_y = false;
  double dx() const { return (x1 - x0) / nx; }
  double dy() const { return (y1 - y0) / ny; }
  // y brought into [y0, y1) when periodic (LIGGGHTS lets a particle pass an
  // end by up to half its skin between re-neighbourings); unchanged otherwise.
  double wrapped_y(double y) const {
    if (!periodic_y || (y >= y0 && y < y1)) return y;
    const double period = y1 - y0;
    const double w = y - period * std::floor((y - y0) / period);
    return w < y1 ? w : y0;
  }
  int cell_of(double x, double y) const {
    const int i = std::clamp(static_cast<int>(std::floor((x - x0) / dx())), 0, nx - 1);
    const int j = std::clamp(static_cast<int>(std::floor((wrapped_y(y) - y0) / dy())), 0, ny - 1);
    return i + nx * j;
  }
};

// The disc's part inside the grid (add_disc without the periodic seam).
inline void add_clipped_disc(const UniformGrid &g, double cx, double cy, double r, std::vector<double> &solid,
                             double scale) {
  const double dx = g.dx(), dy = g.dy(), cell_area = dx * dy;
  const int i0 = std::max(0, static_cast<int>(std::floor((cx - r - g.x0) / dx)));
  const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((cx + r - g.x0) / dx)));
  const int j0 = std::max(0, static_cast<int>(std::floor((cy - r - g.y0) / dy)));
  const int j1 = std::min(g.ny - 1, static_cast<int>(std::floor((cy + r - g.y0) / dy)));
  // Most discs lie in one cell, cross one grid line or one corner: the
  // closed forms of those cases spare most of the asin calls of the general
  // one (same areas to round-off).
  const double disc = M_PI * r * r;
  const bool inside = cx - r >= g.x0 && cx + r <= g.x1 && cy - r >= g.y0 && cy + r <= g.y1;
  if (inside && i0 == i1 && j0 == j1) {
    solid[i0 + g.nx * j0] += disc / cell_area * scale;
    return;
  }
  // The part of the disc below a line at distance u from its centre.
  auto below = [r, disc](double u) { return 2.0 * chord_primitive(u, r) + 0.5 * disc; };
  if (inside && j0 == j1 && i1 == i0 + 1) {
    const double left = below(g.x0 + i1 * dx - cx);
    solid[i0 + g.nx * j0] += left / cell_area * scale;
    solid[i1 + g.nx * j0] += (disc - left) / cell_area * scale;
    return;
  }
  if (inside && i0 == i1 && j1 == j0 + 1) {
    const double lower = below(g.y0 + j1 * dy - cy);
    solid[i0 + g.nx * j0] += lower / cell_area * scale;
    solid[i0 + g.nx * j1] += (disc - lower) / cell_area * scale;
    return;
  }
  if (inside && i1 == i0 + 1 && j1 == j0 + 1) {
    // Across one corner: the quarter below-left of it and the two halves
    // give the four parts (one quadrant area instead of sixteen).
    const double u = g.x0 + i1 * dx - cx, v = g.y0 + j1 * dy - cy;
    const double lower_left = disc_quadrant_area(u, v, r), left = below(u), lower = below(v);
    solid[i0 + g.nx * j0] += lower_left / cell_area * scale;
    solid[i1 + g.nx * j0] += (lower - lower_left) / cell_area * scale;
    solid[i0 + g.nx * j1] += (left - lower_left) / cell_area * scale;
    solid[i1 + g.nx * j1] += (disc - left - lower + lower_left) / cell_area * scale;
    return;
  }
  for (int j = j0; j <= j1; ++j) {
    const double ylo = g.y0 + j * dy, yhi = g.y0 + (j + 1) * dy;
    for (int i = i0; i <= i1; ++i) {
      const double xlo = g.x0 + i * dx, xhi = g.x0 + (i + 1) * dx;
      solid[i + g.nx * j] += disc_rectangle_area(cx, cy, r, xlo, xhi, ylo, yhi) / cell_area * scale;
    }
  }
}

// Add the solid area fraction of one disc to `solid` (size nx ny): the exact
// area of the disc in every cell it touches over the cell area. A disc that
// crosses the domain boundary adds only its part inside; on a periodic grid
// the part beyond an end comes in at the other (the disc and its image one
// period away, each clipped). `scale` weighs the disc (a particle whose
// volume is brought in or out over several steps).
inline void add_disc(const UniformGrid &g, double cx, double cy, double r, std::vector<double> &solid,
                     double scale = 1.0) {
  if (!g.periodic_y) return add_clipped_disc(g, cx, cy, r, solid, scale);
  const double y = g.wrapped_y(cy), period = g.y1 - g.y0;
  add_clipped_disc(g, cx, y, r, solid, scale);
  if (y - r < g.y0) add_clipped_disc(g, cx, y + period, r, solid, scale);
  if (y + r > g.y1) add_clipped_disc(g, cx, y - period, r, solid, scale);
}

// physics.md 3.1: eps_3D = 1 - 2/sqrt(pi sqrt 3) (1 - eps_2D)^1.5, bounded below.
inline double eps3d_from_eps2d(double eps2d, double eps_min) {
  const double solid = std::max(1.0 - eps2d, 0.0);
  return std::max(1.0 - 2.0 / std::sqrt(M_PI * std::sqrt(3.0)) * solid * std::sqrt(solid), eps_min);
}

}  // namespace liggfoam

#endif
