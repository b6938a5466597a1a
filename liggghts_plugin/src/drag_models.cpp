#include "drag_models.h"

#include <cmath>

namespace liggfoam {

namespace {

double norm(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// F = pi/8 d_p^2 C rho |u-v| (u-v) * porosity_factor, for a drag coefficient C.
void apply(const double slip[3], double speed, double coefficient, double factor, double d_p,
           const GasProperties &gas, double force[3]) {
  const double scale = M_PI / 8.0 * d_p * d_p * coefficient * gas.density * speed * factor;
  for (int k = 0; k < 3; ++k) force[k] = scale * slip[k];
}

// The source's law: C = 24 mu eps^-3.7 / (rho |u-v| d_p)
//                     + 3.6 mu^0.313 eps^-4.387 / (rho |u-v| d_p)^0.313, times eps^2.
void pcdd(const double slip[3], double eps, double d_p, const GasProperties &gas, double force[3]) {
  const double speed = norm(slip);
  if (speed == 0.0) { force[0] = force[1] = force[2] = 0.0; return; }
  const double re = gas.density * speed * d_p / gas.viscosity;
  const double c = 24.0 * std::pow(eps, -3.7) / re + 3.6 * std::pow(eps, -4.387) / std::pow(re, 0.313);
  apply(slip, speed, c, eps * eps, d_p, gas, force);
}

// Wen & Yu: Schiller-Naumann C_d of Re = eps rho |u-v| d_p / mu, times eps^2 eps^-4.7.
void wen_yu(const double slip[3], double eps, double d_p, const GasProperties &gas, double force[3]) {
  const double speed = norm(slip);
  if (speed == 0.0) { force[0] = force[1] = force[2] = 0.0; return; }
  const double re = eps * gas.density * speed * d_p / gas.viscosity;
  const double cd = re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
  apply(slip, speed, cd, eps * eps * std::pow(eps, -4.7), d_p, gas, force);
}

struct Entry { const char *name; DragLaw law; bool cell_porosity; };
const Entry laws[] = {
  {"pcdd", &pcdd, false},
  {"pcdd-wenyu", &wen_yu, false},
  {"wenyu-cell", &wen_yu, true},
};

}  // namespace

DragLaw find_drag_law(const std::string &name) {
  for (const auto &e : laws)
    if (name == e.name) return e.law;
  return nullptr;
}

bool drag_law_uses_cell_porosity(const std::string &name) {
  for (const auto &e : laws)
    if (name == e.name) return e.cell_porosity;
  return false;
}

const std::vector<std::string> &drag_law_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto &e : laws) out.push_back(e.name);
    return out;
  }();
  return names;
}

}  // namespace liggfoam
