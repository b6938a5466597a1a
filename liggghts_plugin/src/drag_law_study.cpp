// The study's printed law (physics.md 3.2):
//   F = pi/8 d_p^2 C rho |u-v| (u-v) eps^2,
//   C = 24 mu eps^-3.7 / (rho |u-v| d_p) + 3.6 mu^0.313 eps^-4.387 / (rho |u-v| d_p)^0.313.
#include <cmath>

#include "drag_law_common.h"

namespace liggfoam {

namespace {

// Factors: a = 24 eps^-1.7, b = 3.6 eps^-2.387 (eps^2 folded in). The first
// term is linear in the slip (Stokes-like), the second goes as Re^0.687.
DragFactors prepare(double eps) {
  // One logarithm for both powers (two pows cost twice as much).
  const double log_eps = std::log(eps);
  return {24.0 * std::exp(-1.7 * log_eps), 3.6 * std::exp(-2.387 * log_eps)};
}

void force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas, double *cache,
           double out[3]) {
  const double speed = drag_detail::norm(slip);
  const double re = gas.density * speed * d_p / gas.viscosity;
  // pi/8 d^2 rho |u-v| C eps^2 = pi/8 d mu a + pi/8 d^2 rho |u-v| b Re^-0.313
  double scale = M_PI / 8.0 * d_p * gas.viscosity * k.a;
  if (re > 0.0)
    scale += M_PI / 8.0 * d_p * d_p * gas.density * speed * k.b * drag_detail::reynolds_power<-313, 1000>(re, cache);
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

// force() over a batch: the speed and Re, Re^-0.313, then the scale and
// the force, each pass a loop that vectorises.
LIGGFOAM_BATCH_CLONES void speeds(int n, const double *__restrict sx, const double *__restrict sy,
                                  const double *__restrict sz, const double *__restrict d_p, double density,
                                  double viscosity, double *__restrict speed, double *__restrict re) {
  for (int i = 0; i < n; ++i) {
    speed[i] = std::sqrt(sx[i] * sx[i] + sy[i] * sy[i] + sz[i] * sz[i]);
    re[i] = density * speed[i] * d_p[i] / viscosity;
  }
}

LIGGFOAM_BATCH_CLONES void scaled(int n, const double *__restrict a, const double *__restrict b,
                                  const double *__restrict d_p, const double *__restrict speed,
                                  const double *__restrict re, const double *__restrict power, double density,
                                  double viscosity, const double *__restrict sx, const double *__restrict sy,
                                  const double *__restrict sz, double *__restrict fx, double *__restrict fy,
                                  double *__restrict fz) {
  for (int i = 0; i < n; ++i) {
    const double d = d_p[i];
    const double linear = M_PI / 8.0 * d * viscosity * a[i];
    const double inertial = M_PI / 8.0 * d * d * density * speed[i] * b[i] * power[i];
    const double scale = re[i] > 0.0 ? linear + inertial : linear;
    fx[i] = scale * sx[i];
    fy[i] = scale * sy[i];
    fz[i] = scale * sz[i];
  }
}

void force_batch(const DragBatch &batch, const GasProperties &gas) {
  double *speed = batch.work[0], *re = batch.work[1], *power = batch.work[2];
  speeds(batch.n, batch.slip[0], batch.slip[1], batch.slip[2], batch.d_p, gas.density, gas.viscosity, speed, re);
  drag_detail::reynolds_powers<-313, 1000>(batch.n, re, batch.cache, power);
  scaled(batch.n, batch.a, batch.b, batch.d_p, speed, re, power, gas.density, gas.viscosity, batch.slip[0],
         batch.slip[1], batch.slip[2], batch.out[0], batch.out[1], batch.out[2]);
}

}  // namespace

const DragLaw study_drag_law{"study", "eps, |u-v|", &prepare, &force, &force_batch};

}  // namespace liggfoam
