// The drag laws of physics.md 3.2 behind one interface, each a pure function of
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

// Re^p of a law kept per particle, so that a DEM step need not call pow:
// the slip changes little from one DEM step to the next, and a Reynolds
// number within 0.5 % of the one last evaluated exactly is reached by the
// binomial series of (Re / Re_ref)^p to the fourth order. Its truncation
// error is below |C(p, 5)| 0.005^5 < 4e-13 relative for the laws' |p| < 1;
// further away the reference is renewed with pow. The cache is two doubles
// (so that it can live in a fix's per-atom columns):
enum ReynoldsPowerCache { RE_INVERSE_REFERENCE = 0,  // 1 / Re_ref; 0: none yet
                          RE_REFERENCE_POWER,        // Re_ref^p
                          RE_CACHE_SIZE };

struct DragLaw {
  const char *name;
  bool uses_cell_porosity;  // the particle's PAF cell porosity instead of its eps_i
  DragFactors (*prepare)(double eps);
  // Force on the particle [N] for slip = u - v (3 components). With a
  // cache, Re^p comes from it (and renews it); without one, from pow.
  void (*force)(const double slip[3], const DragFactors &factors, double d_p,
                const GasProperties &gas, double *cache, double out[3]);

  void evaluate(const double slip[3], double eps, double d_p, const GasProperties &gas,
                double out[3], double *cache = nullptr) const {
    force(slip, prepare(eps), d_p, gas, cache, out);
  }
};

// "pcdd" (the source's law), "pcdd-wenyu", "wenyu-cell", "gidaspow-cell"; nullptr if unknown.
const DragLaw *find_drag_law(const std::string &name);

const std::vector<std::string> &drag_law_names();

}  // namespace liggfoam

#endif
