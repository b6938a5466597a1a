// fix wall/vdw: van der Waals attraction between particles and the riser's
// walls (physics.md 3.4): twice the pair value, F = H_a R / (6 max(s, H0)^2)
// with s = distance to the wall - R (for a diameter d_p: H_a d_p / (12 s^2)),
// towards the wall, for gaps below the cut-off.
//
// Syntax: fix ID group wall/vdw H_a h0 H0 [cutgap s_c] [walls FACE ...]
//   h0 (required): the minimum separation that caps the force [m], the
//   material's (the study's table), as pair vdw/hamaker's
//   FACE = xlo xhi ylo yhi zlo zhi: faces of the simulation box; default
//   xlo xhi ylo (the riser's side walls and its bottom; the slab's z faces
//   are left out since particle centres sit in the mid-plane).
#ifndef LIGGFOAM_FIX_WALL_VDW_H
#define LIGGFOAM_FIX_WALL_VDW_H

#include <vector>

#include "callback_timer.h"
#include "fix.h"

namespace liggfoam {

class FixWallVdw : public LAMMPS_NS::Fix {
 public:
  FixWallVdw(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);

  int setmask() override;

  void post_run() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;
  double compute_vector(int i) override;  // total force of the walls on the group, x y z

 private:
  liggfoam::CallbackTimer force_timer_;
  struct Wall { int axis; int side; };  // side -1: lower face, +1: upper face
  std::vector<Wall> walls_;
  double gap(const Wall &w, const double *x, double radius) const;  // surface to wall [m]
  double hamaker_ = 0.0, h0_ = -1.0, cut_gap_ = -1.0;  // h0 < 0: not given; cut_gap < 0: the particle radius
  double total_[3] = {0, 0, 0};
  bool total_current_ = false;
  double local_total_[3] = {0, 0, 0};
  // The group's particles that can come within the cut-off of a wall
  // before LIGGGHTS next re-neighbours, in slot order, and the neighbour
  // build they were found at.
  std::vector<int> near_walls_;
  LAMMPS_NS::bigint found_at_ = -1;
  void find_near_walls();
};

}  // namespace liggfoam

#endif
