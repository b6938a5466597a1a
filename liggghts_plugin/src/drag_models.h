// The drag laws of SPEC.md 3.2 behind one interface: each a pure function of
// the slip velocity u - v, the porosity, the particle diameter and the gas.
// Reference: liggfoam.kernels.drag_force (same names, same formulas).
#ifndef LIGGFOAM_DRAG_MODELS_H
#define LIGGFOAM_DRAG_MODELS_H

#include <string>
#include <vector>

namespace liggfoam {

struct GasProperties {
  double density;    // rho_g [kg/m3]
  double viscosity;  // mu_g [Pa s]
};

// Force on the particle [N] for slip = u - v (3 components).
using DragLaw = void (*)(const double slip[3], double eps, double d_p,
                         const GasProperties &gas, double force[3]);

// "pcdd" (the source's law), "pcdd-wenyu", "wenyu-cell"; nullptr if unknown.
DragLaw find_drag_law(const std::string &name);

// Whether the law takes the particle's cell porosity instead of its own eps_i.
bool drag_law_uses_cell_porosity(const std::string &name);

const std::vector<std::string> &drag_law_names();

}  // namespace liggfoam

#endif
