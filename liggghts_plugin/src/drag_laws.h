// The drag laws of physics.md 3.2 and 3.2a, one family: each law a pure
// function of the slip velocity u - v, a porosity, the particle diameter and
// the gas, described by a small record (name, what it needs) and selected by
// name. Which porosity a law is evaluated at and the correction that
// multiplies it are the other two parts of a drag choice (drag_choice.h).
// Reference: liggfoam.models.drag (the same names, formulas written anew).
//
// A law has two stages because the porosity changes only when the
// neighbourhood is updated (once per exchange) while the slip changes every
// DEM step: prepare() turns eps into the law's porosity factors, force()
// uses them with the current slip. evaluate() does both.
#ifndef LIGGFOAM_DRAG_LAWS_H
#define LIGGFOAM_DRAG_LAWS_H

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

// Particles of one DEM step in structure-of-arrays form, for a law's batch
// loop: the slip u - v by component, the porosity factors, d_p, the Re^p
// cache's two values (read and renewed) and the force out. The arrays do
// not overlap; `work` is room for a law's intermediate values (n each).
struct DragBatch {
  int n;
  const double *slip[3];
  const double *a, *b, *d_p;
  double *cache[RE_CACHE_SIZE];
  double *out[3];
  double *work[3];
};

struct DragLaw {
  const char *name;
  const char *needs;  // what it depends on besides the gas and d_p: "eps, |u-v|"
  DragFactors (*prepare)(double eps);
  // Force on the particle [N] for slip = u - v (3 components), the drag
  // alone (the particle's -V_p grad p is apart). With a cache, Re^p comes
  // from it (and renews it); without one, from pow.
  void (*force)(const double slip[3], const DragFactors &factors, double d_p, const GasProperties &gas,
                double *cache, double out[3]);
  // The same for a batch, written so that it vectorises: per particle the
  // operations of force(), in its order, so the same bits. nullptr: force()
  // per particle.
  void (*force_batch)(const DragBatch &batch, const GasProperties &gas);

  void forces(const DragBatch &batch, const GasProperties &gas) const;

  void evaluate(const double slip[3], double eps, double d_p, const GasProperties &gas,
                double out[3], double *cache = nullptr) const {
    force(slip, prepare(eps), d_p, gas, cache, out);
  }
};

// Each law's record, defined in its own file (drag_law_NAME.cpp).
extern const DragLaw study_drag_law, wen_yu_drag_law, wen_yu_total_drag_law, gidaspow_drag_law,
    di_felice_drag_law, beetstra_drag_law;

// Every law, in the order `liggfoam keys` lists them; nullptr if unknown.
const std::vector<const DragLaw *> &drag_laws();
const DragLaw *find_drag_law(const std::string &name);

}  // namespace liggfoam

#endif
