// pair vdw/hamaker: van der Waals attraction between spheres (physics.md 3.4),
//   F = H_a R_eff / (6 max(s, H0)^2),  R_eff = R_i R_j / (R_i + R_j),
// which for equal diameters d_p is the study's H_a d_p / (24 max(s, H0)^2),
// acting along the line of centres for surface gaps s below a cut-off gap
// (pairs in contact included, with the capped value).
//
// Syntax: pair_style vdw/hamaker H_a h0 H0 [cutgap s_c]
//   H_a    Hamaker constant [J]
//   h0     minimum separation that caps the force [m]; required: it is a
//          parameter of the material (the study's table), not the style's
//   cutgap largest surface gap that feels the force [m], default: the
//          largest particle radius (d_p/2 for a monodisperse bed)
#ifndef LIGGFOAM_PAIR_VDW_HAMAKER_H
#define LIGGFOAM_PAIR_VDW_HAMAKER_H

#include <vector>

#include "lmptype.h"
#include "pair.h"

#include "near_pair_list.h"

namespace liggfoam {

class PairVdwHamaker : public LAMMPS_NS::Pair {
 public:
  explicit PairVdwHamaker(LAMMPS_NS::LAMMPS *lmp);
  ~PairVdwHamaker() override;

  void compute(int eflag, int vflag) override;
  void settings(int narg, char **arg) override;
  void coeff(int narg, char **arg) override;
  void init_style() override;
  double init_one(int i, int j) override;
  // Restart files keep the constants (pair_coeff is given again).
  void write_restart_settings(FILE *fp) override;
  void read_restart_settings(FILE *fp, int major, int minor) override;

 private:
  double hamaker_ = 0.0;       // [J]
  double h0_ = -1.0;           // [m]; < 0 until given
  double cut_gap_ = -1.0;      // [m]; < 0 until set (keyword or init_style)
  bool cut_gap_given_ = false;
  double max_radius_ = 0.0;    // largest radius present or to be inserted
  NearPairList pairs_;
  std::vector<double> pair_forces_;  // a step's pair forces on the first and on the second atom, by component
  std::vector<unsigned char> inside_bits_;  // which of each eight pairs are within the cut-off
  LAMMPS_NS::bigint pairs_built_at_ = -1;  // LIGGGHTS's neighbor->ncalls at the list's build

  void allocate();
  double largest_radius() const;
};

}  // namespace liggfoam

#endif
