// Gidaspow (1994): Ergun below eps = 0.8, Wen & Yu above; the drag alone,
// beta V_p (u-v) / (1 - eps) (the particle's -V_p grad p is apart):
//   eps < 0.8: F = V_p (150 (1-eps) mu / (eps d^2) + 1.75 rho |u-v| / d) (u-v)
//   else:      F = pi/8 d^2 C_d rho |u-v| (u-v) eps^-1.65, C_d of Re = eps rho |u-v| d / mu.
#include <cmath>

#include "drag_law_common.h"

namespace liggfoam {

namespace {

constexpr double ergun_below = 0.8;

// Factors: a = 150 (1-eps) / eps (Ergun) or eps^-1.65 (Wen & Yu), b = eps.
DragFactors prepare(double eps) { return {eps < ergun_below ? 150.0 * (1.0 - eps) / eps : std::pow(eps, -1.65), eps}; }

void force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas, double *cache,
           double out[3]) {
  const double speed = drag_detail::norm(slip);
  double scale;
  if (k.b < ergun_below) {
    const double volume = M_PI / 6.0 * d_p * d_p * d_p;
    scale = volume * (k.a * gas.viscosity / (d_p * d_p) + 1.75 * gas.density * speed / d_p);
  } else {
    scale = M_PI / 8.0 * d_p * d_p * gas.density * drag_detail::schiller_naumann_cd_speed(speed, k.b, d_p, gas, cache) * k.a;
  }
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

}  // namespace

const DragLaw gidaspow_drag_law{"gidaspow", "eps, |u-v|", &prepare, &force, nullptr};

}  // namespace liggfoam
