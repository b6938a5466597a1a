// Wen & Yu (1966), Schiller and Naumann's C_d at Re = eps rho |u-v| d_p / mu,
// in two forms:
//   wen-yu:       F = pi/8 d_p^2 C_d rho |u-v| (u-v) eps^2 eps^-3.65, the drag
//                 alone (Gidaspow's beta with eps^-2.65), for a model that
//                 applies the particle's -V_p grad p apart, as fix pcdd/drag does;
//   wen-yu-total: the same with eps^-4.7, Wen & Yu's whole fluid-particle
//                 force (their Richardson-Zaki exponent), which with -V_p grad p
//                 applied apart counts the pressure's share twice: 1/eps times
//                 the drag alone (twice Ergun's in a packed bed). The older
//                 names pcdd-wenyu and wenyu-cell are this form.
#include <cmath>

#include "drag_law_common.h"

namespace liggfoam {

namespace {

// Factors: a = eps^2 times the porosity function, b = eps.
DragFactors prepare_drag_alone(double eps) { return {std::pow(eps, -1.65), eps}; }
DragFactors prepare_total_force(double eps) { return {std::pow(eps, -2.7), eps}; }

void force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas, double *cache,
           double out[3]) {
  const double speed = drag_detail::norm(slip);
  const double cd_speed = drag_detail::schiller_naumann_cd_speed(speed, k.b, d_p, gas, cache);
  const double scale = M_PI / 8.0 * d_p * d_p * gas.density * cd_speed * k.a;
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

}  // namespace

const DragLaw wen_yu_drag_law{"wen-yu", "eps, |u-v|", &prepare_drag_alone, &force, nullptr};
const DragLaw wen_yu_total_drag_law{"wen-yu-total", "eps, |u-v|", &prepare_total_force, &force, nullptr};

}  // namespace liggfoam
