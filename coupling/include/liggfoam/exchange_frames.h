// What each end requires of the other's exchange frame (PROTOCOL.md, Per
// exchange), checked on a FrameView: the kind and step, the fields with
// their types, components and sizes, the ids, and that every number is
// finite (a NaN or Inf stops the run at the exchange where it appears, with
// the particle or cell named). One place for fix couple/socket, pcddFoam
// and the fuzz harness, so that the harness tests what the codes run.
#ifndef LIGGFOAM_EXCHANGE_FRAMES_H
#define LIGGFOAM_EXCHANGE_FRAMES_H

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "liggfoam/frame.h"
#include "liggfoam/handshake.h"

namespace liggfoam {
namespace protocol {

namespace detail {
inline std::string brief(double v) { char b[32]; std::snprintf(b, sizeof b, "%.6g", v); return b; }

// The first value of `n` x `ncomp` that is not finite, as "NAME of particle
// ID (component C) is VALUE", or "" if all are.
inline std::string first_not_finite(const char *name, const double *v, uint64_t n, uint32_t ncomp,
                                    const int64_t *ids, const char *what = "particle") {
  for (uint64_t k = 0; k < n * ncomp; ++k) {
    if (std::isfinite(v[k])) continue;
    const uint64_t element = k / ncomp;
    std::string where = std::string(what) + " " + std::to_string(ids ? ids[element] : static_cast<int64_t>(element));
    if (ncomp > 1) where += " (component " + std::to_string(k % ncomp) + ")";
    return std::string(name) + " of " + where + " is " + num(v[k]);
  }
  return "";
}
inline void require_finite(const std::string &frame, const char *name, const double *v, uint64_t n, uint32_t ncomp,
                           const int64_t *ids, const char *what = "particle") {
  const std::string bad = first_not_finite(name, v, n, ncomp, ids, what);
  if (!bad.empty()) throw ProtocolError(frame + ": " + bad);
}
}  // namespace detail

// Limits on the particles a CFD side receives: the riser's walls and bottom
// (x0 x1 y0: a particle centre beyond them left the domain other than
// through the outlet, the top, where fix riser/feed takes particles out at
// the next re-neighbouring), and the largest |v| dem_dt / d_p (a particle
// that moves a large part of its diameter in one DEM step misses contacts).
struct ParticleLimits {
  double x0 = -HUGE_VAL, x1 = HUGE_VAL, y0 = -HUGE_VAL;
  double max_cfl = HUGE_VAL, dem_dt = 0.0;
};

// DEM_TO_CFD as the CFD side reads it.
struct ParticlesFrame {
  uint64_t n = 0;
  const int64_t *id = nullptr;
  const double *x = nullptr, *v = nullptr, *radius = nullptr, *force = nullptr;
};

inline ParticlesFrame read_particles(const FrameView &f, int64_t step, const ParticleLimits &bounds = {}) {
  expect(f, Kind::dem_to_cfd, step, "DEM side");
  ParticlesFrame p;
  p.n = static_cast<uint64_t>(f.count);
  p.id = f.require("id", Type::i64, 1, p.n).i64();
  p.x = f.require("x", Type::f64, 3, p.n).f64();
  p.v = f.require("v", Type::f64, 3, p.n).f64();
  p.radius = f.require("radius", Type::f64, 1, p.n).f64();
  p.force = f.require("force", Type::f64, 3, p.n).f64();
  const std::string what = "DEM_TO_CFD of step " + std::to_string(step);
  for (uint64_t k = 1; k < p.n; ++k)
    if (p.id[k] <= p.id[k - 1])
      throw ProtocolError(what + ": ids not increasing (" + std::to_string(p.id[k - 1]) + " then " +
                          std::to_string(p.id[k]) + ")");
  detail::require_finite(what, "position", p.x, p.n, 3, p.id);
  detail::require_finite(what, "velocity", p.v, p.n, 3, p.id);
  detail::require_finite(what, "radius", p.radius, p.n, 1, p.id);
  detail::require_finite(what, "force", p.force, p.n, 3, p.id);
  for (uint64_t k = 0; k < p.n; ++k) {
    if (!(p.radius[k] > 0))
      throw ProtocolError(what + ": radius of particle " + std::to_string(p.id[k]) + " is " + num(p.radius[k]));
    const double x = p.x[3 * k], y = p.x[3 * k + 1];
    if (x < bounds.x0 || x > bounds.x1 || y < bounds.y0)
      throw ProtocolError(what + ": particle " + std::to_string(p.id[k]) + " at x = " + num(x) + " m, y = " +
                          num(y) + " m left the riser (walls x = " + num(bounds.x0) + ", " + num(bounds.x1) +
                          " m, bottom y = " + num(bounds.y0) + " m) other than through the outlet");
    const double *v = p.v + 3 * k;
    const double cfl = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * bounds.dem_dt / (2 * p.radius[k]);
    if (cfl > bounds.max_cfl)
      throw ProtocolError(what + ": particle " + std::to_string(p.id[k]) + " moves " + detail::brief(cfl) +
                          " of its diameter per DEM step (|v| = " +
                          detail::brief(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])) +
                          " m/s), above max_particle_cfl " + detail::brief(bounds.max_cfl));
  }
  return p;
}

// CFD_TO_DEM as the DEM side reads it: the answer to the particles `asked`
// (the ids sent with that step), on a grid of `cells` cells.
struct GasFrame {
  uint64_t n = 0;
  const double *u = nullptr, *gradp = nullptr, *eps_cell = nullptr, *eps_field = nullptr;
};

inline GasFrame read_gas(const FrameView &f, int64_t step, const std::vector<int64_t> &asked, uint64_t cells) {
  expect(f, Kind::cfd_to_dem, step, "CFD side");
  GasFrame g;
  g.n = asked.size();
  if (static_cast<uint64_t>(f.count) != g.n)
    throw ProtocolError("the CFD side answered step " + std::to_string(step) + " for " + std::to_string(f.count) +
                        " particles, " + std::to_string(g.n) + " were sent");
  const int64_t *id = f.require("id", Type::i64, 1, g.n).i64();
  if (g.n > 0 && std::memcmp(id, asked.data(), sizeof(int64_t) * g.n) != 0)
    throw ProtocolError("the CFD side's ids differ from those sent with step " + std::to_string(step));
  g.u = f.require("u", Type::f64, 3, g.n).f64();
  g.gradp = f.require("gradp", Type::f64, 3, g.n).f64();
  g.eps_cell = f.require("eps_cell", Type::f64, 1, g.n).f64();
  g.eps_field = f.require("eps_field", Type::f64, 1, cells).f64();
  const std::string what = "CFD_TO_DEM of step " + std::to_string(step);
  detail::require_finite(what, "gas velocity", g.u, g.n, 3, id);
  detail::require_finite(what, "pressure gradient", g.gradp, g.n, 3, id);
  detail::require_finite(what, "cell porosity", g.eps_cell, g.n, 1, id);
  detail::require_finite(what, "porosity", g.eps_field, cells, 1, nullptr, "cell");
  return g;
}

}  // namespace protocol
}  // namespace liggfoam

#endif
