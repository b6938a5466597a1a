// The drag laws of SPEC.md 3.2 behind one interface, each a pure function of
// the slip velocity u - v, the porosity, the particle diameter and the gas.
// Reference: liggfoam.kernels.drag_force (same names, same formulas).
//
// A law has two stages because the porosity changes only when the
// neighbourhood is updated (once per exchange) while the slip changes every
// DEM step: prepare() turns eps into the law's porosity factors, force()
// uses them with the current slip. evaluate() does both.
#ifndef LIGGFOAM_DRAG_MODELS_H
#define LIGGFOAM_DRAG_MODELS_H

#include <string>
#include <vector>

namespace liggfoam {

struct GasProperties {
  double density;    // rho_g [kg/m3]
  double viscosity;  // mu_g [Pa s]
};

struct DragFactors {
  double a, b;  // law-specific functions of the porosity
};

struct DragLaw {
  const char *name;
  bool uses_cell_porosity;  // the particle's PAF cell porosity instead of its eps_i
  DragFactors (*prepare)(double eps);
  // Force on the particle [N] for slip = u - v (3 components).
  void (*force)(const double slip[3], const DragFactors &factors, double d_p,
                const GasProperties &gas, double out[3]);

  void evaluate(const double slip[3], double eps, double d_p, const GasProperties &gas,
                double out[3]) const {
    force(slip, prepare(eps), d_p, gas, out);
  }
};

// "pcdd" (the source's law), "pcdd-wenyu", "wenyu-cell"; nullptr if unknown.
const DragLaw *find_drag_law(const std::string &name);

const std::vector<std::string> &drag_law_names();

}  // namespace liggfoam

#endif
