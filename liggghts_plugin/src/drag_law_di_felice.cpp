// Di Felice (1994): F = pi/8 d_p^2 C_d0 rho eps^2 |u-v| (u-v) eps^-chi with
//   C_d0 = (0.63 + 4.8 / sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
//   Re = eps rho |u-v| d_p / mu.
// The porosity's exponent depends on the slip, so each step takes exp and log.
#include <cmath>

#include "drag_law_common.h"

namespace liggfoam {

namespace {

// Factors: a = ln eps, b = eps.
DragFactors prepare(double eps) { return {std::log(eps), eps}; }

void force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas, double *,
           double out[3]) {
  const double speed = drag_detail::norm(slip);
  const double re = k.b * gas.density * speed * d_p / gas.viscosity;
  if (!(re > 0.0)) {
    for (int c = 0; c < 3; ++c) out[c] = 0.0;
    return;
  }
  const double log_re = std::log10(re);
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * (1.5 - log_re) * (1.5 - log_re));
  const double root = 0.63 + 4.8 / std::sqrt(re);
  const double scale = M_PI / 8.0 * d_p * d_p * gas.density * root * root * speed * std::exp((2.0 - chi) * k.a);
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

}  // namespace

const DragLaw di_felice_drag_law{"di-felice", "eps, |u-v|", &prepare, &force, nullptr};

}  // namespace liggfoam
