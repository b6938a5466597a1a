// Beetstra, van der Hoef and Kuipers (AIChE J. 53 (2007) 489), monodisperse:
// F = 3 pi mu d_p eps (F0 + F1) (u-v), the drag alone, with phi = 1 - eps,
// Re = eps rho |u-v| d_p / mu,
//   F0 = 10 phi / eps^2 + eps^2 (1 + 1.5 sqrt(phi)),
//   F1 = 0.413 Re / (24 eps^2) (1/eps + 3 phi eps + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-(1 + 4 phi)/2).
#include <cmath>

#include "drag_law_common.h"

namespace liggfoam {

namespace {

// Factors: a = F0 (a function of eps alone), b = eps.
DragFactors prepare(double eps) {
  const double phi = 1.0 - eps;
  return {10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi)), eps};
}

void force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas, double *,
           double out[3]) {
  const double eps = k.b, phi = 1.0 - eps;
  const double speed = drag_detail::norm(slip);
  const double re = eps * gas.density * speed * d_p / gas.viscosity;
  double f1 = 0.0;
  if (re > 0.0)
    f1 = 0.413 * re / (24.0 * eps * eps) * (1.0 / eps + 3.0 * phi * eps + 8.4 * std::pow(re, -0.343))
         / (1.0 + std::pow(10.0, 3.0 * phi) * std::pow(re, -0.5 * (1.0 + 4.0 * phi)));
  const double scale = 3.0 * M_PI * gas.viscosity * d_p * eps * (k.a + f1);
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

}  // namespace

const DragLaw beetstra_drag_law{"beetstra", "eps, |u-v|", &prepare, &force, nullptr};

}  // namespace liggfoam
