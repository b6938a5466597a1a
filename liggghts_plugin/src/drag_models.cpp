#include "drag_models.h"

#include <cmath>

namespace liggfoam {

namespace {

double norm(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Re^P for Re > 0, from the cache where Re is within 0.5 % of its reference.
template <int Numerator, int Denominator>
double reynolds_power(double re, double *cache) {
  constexpr double p = static_cast<double>(Numerator) / Denominator;
  if (cache) {
    const double x = re * cache[RE_INVERSE_REFERENCE] - 1.0;
    if (std::fabs(x) <= 5e-3) {
      constexpr double c1 = p, c2 = c1 * (p - 1.0) / 2.0, c3 = c2 * (p - 2.0) / 3.0, c4 = c3 * (p - 3.0) / 4.0;
      return cache[RE_REFERENCE_POWER] * (1.0 + x * (c1 + x * (c2 + x * (c3 + x * c4))));
    }
  }
  const double value = std::pow(re, p);
  if (cache) {
    cache[RE_INVERSE_REFERENCE] = 1.0 / re;
    cache[RE_REFERENCE_POWER] = value;
  }
  return value;
}

// The source's law: F = pi/8 d_p^2 C rho |u-v| (u-v) eps^2 with
//   C = 24 mu eps^-3.7 / (rho |u-v| d_p) + 3.6 mu^0.313 eps^-4.387 / (rho |u-v| d_p)^0.313.
// Factors: a = 24 eps^-1.7, b = 3.6 eps^-2.387 (eps^2 folded in). The first
// term is linear in the slip (Stokes-like), the second goes as Re^0.687.
DragFactors pcdd_prepare(double eps) {
  // One logarithm for both powers (two pows cost twice as much).
  const double log_eps = std::log(eps);
  return {24.0 * std::exp(-1.7 * log_eps), 3.6 * std::exp(-2.387 * log_eps)};
}

void pcdd_force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas,
                double *cache, double out[3]) {
  const double speed = norm(slip);
  const double re = gas.density * speed * d_p / gas.viscosity;
  // pi/8 d^2 rho |u-v| C eps^2 = pi/8 d mu a + pi/8 d^2 rho |u-v| b Re^-0.313
  double scale = M_PI / 8.0 * d_p * gas.viscosity * k.a;
  if (re > 0.0) scale += M_PI / 8.0 * d_p * d_p * gas.density * speed * k.b * reynolds_power<-313, 1000>(re, cache);
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

// Wen & Yu: Schiller-Naumann C_d of Re = eps rho |u-v| d_p / mu, times eps^2 eps^-4.7.
// Factors: a = eps^-2.7, b = eps.
DragFactors wen_yu_prepare(double eps) { return {std::pow(eps, -2.7), eps}; }

void wen_yu_force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas,
                  double *cache, double out[3]) {
  const double speed = norm(slip);
  const double re = k.b * gas.density * speed * d_p / gas.viscosity;
  // C_d |u-v|: 24 mu / (eps rho d) (1 + 0.15 Re^0.687) below Re = 1000, 0.44 |u-v| above.
  const double cd_speed = re < 1000.0
      ? 24.0 * gas.viscosity / (k.b * gas.density * d_p) * (1.0 + 0.15 * (re > 0.0 ? reynolds_power<687, 1000>(re, cache) : 0.0))
      : 0.44 * speed;
  const double scale = M_PI / 8.0 * d_p * d_p * gas.density * cd_speed * k.a;
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

// Gidaspow (1994), with the porosity of the particle's cell: Ergun below
// eps = 0.8, Wen & Yu above; the drag alone, beta V_p (u-v) / (1 - eps) (the
// particle's -V_p grad p is apart):
//   eps < 0.8: F = V_p (150 (1-eps) mu / (eps d^2) + 1.75 rho |u-v| / d) (u-v)
//   else:      F = pi/8 d^2 C_d rho |u-v| (u-v) eps^-1.65, C_d of Re = eps rho |u-v| d / mu.
// Factors: a = 150 (1-eps) / eps (Ergun) or eps^-1.65 (Wen & Yu), b = eps.
constexpr double gidaspow_switch = 0.8;

DragFactors gidaspow_prepare(double eps) {
  return {eps < gidaspow_switch ? 150.0 * (1.0 - eps) / eps : std::pow(eps, -1.65), eps};
}

void gidaspow_force(const double slip[3], const DragFactors &k, double d_p, const GasProperties &gas,
                    double *cache, double out[3]) {
  const double speed = norm(slip);
  double scale;
  if (k.b < gidaspow_switch) {
    const double volume = M_PI / 6.0 * d_p * d_p * d_p;
    scale = volume * (k.a * gas.viscosity / (d_p * d_p) + 1.75 * gas.density * speed / d_p);
  } else {
    const double re = k.b * gas.density * speed * d_p / gas.viscosity;
    const double cd_speed = re < 1000.0
        ? 24.0 * gas.viscosity / (k.b * gas.density * d_p) * (1.0 + 0.15 * (re > 0.0 ? reynolds_power<687, 1000>(re, cache) : 0.0))
        : 0.44 * speed;
    scale = M_PI / 8.0 * d_p * d_p * gas.density * cd_speed * k.a;
  }
  for (int c = 0; c < 3; ++c) out[c] = scale * slip[c];
}

const DragLaw laws[] = {
  {"pcdd", false, &pcdd_prepare, &pcdd_force},
  {"pcdd-wenyu", false, &wen_yu_prepare, &wen_yu_force},
  {"wenyu-cell", true, &wen_yu_prepare, &wen_yu_force},
  {"gidaspow-cell", true, &gidaspow_prepare, &gidaspow_force},
};

}  // namespace

const DragLaw *find_drag_law(const std::string &name) {
  for (const auto &law : laws)
    if (name == law.name) return &law;
  return nullptr;
}

const std::vector<std::string> &drag_law_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto &law : laws) out.push_back(law.name);
    return out;
  }();
  return names;
}

}  // namespace liggfoam
