#include "fix_wall_vdw.h"

#include <mpi.h>

#include <algorithm>
#include <string>

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "neighbor.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggfoam {

FixWallVdw::FixWallVdw(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  if (narg < 4) error->all(FLERR, "Illegal fix wall/vdw command: expected the Hamaker constant [J]");
  hamaker_ = force->numeric(FLERR, arg[3]);
  if (!(hamaker_ > 0.0)) error->all(FLERR, "fix wall/vdw: Hamaker constant must be > 0");
  const char *faces[] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
  bool walls_given = false;
  for (int iarg = 4; iarg < narg;) {
    const std::string key = arg[iarg];
    if (key == "h0" || key == "cutgap") {
      if (iarg + 1 >= narg) error->all(FLERR, ("fix wall/vdw: keyword '" + key + "' needs a value").c_str());
      const double value = force->numeric(FLERR, arg[iarg + 1]);
      if (!(value > 0.0)) error->all(FLERR, ("fix wall/vdw: " + key + " must be > 0").c_str());
      (key == "h0" ? h0_ : cut_gap_) = value;
      iarg += 2;
    } else if (key == "walls") {
      walls_given = true;
      ++iarg;
      while (iarg < narg) {
        int face = -1;
        for (int f = 0; f < 6; ++f)
          if (std::string(arg[iarg]) == faces[f]) face = f;
        if (face < 0) break;
        walls_.push_back({face / 2, face % 2 ? +1 : -1});
        ++iarg;
      }
      if (walls_.empty()) error->all(FLERR, "fix wall/vdw: 'walls' needs one or more of xlo xhi ylo yhi zlo zhi");
    } else {
      error->all(FLERR, ("fix wall/vdw: unknown keyword '" + key + "' (known: h0, cutgap, walls)").c_str());
    }
  }
  if (!(h0_ > 0.0)) error->all(FLERR, "fix wall/vdw: give h0, the minimum separation that caps the force [m]");
  // The side walls by default: the inlet plane (ylo) is not a solid wall.
  if (!walls_given) walls_ = {{0, -1}, {0, +1}};
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 1;
}

int FixWallVdw::setmask() { return POST_FORCE | POST_RUN; }

void FixWallVdw::post_run() { liggfoam::report_timers(lmp, "wall/vdw", {{"force", &force_timer_}}); }

void FixWallVdw::setup(int vflag) {
  if (!atom->radius_flag) error->all(FLERR, "fix wall/vdw needs per-particle radius (atom_style granular)");
  post_force(vflag);
}

double FixWallVdw::gap(const Wall &w, const double *x, double radius) const {
  const double plane = w.side < 0 ? domain->boxlo[w.axis] : domain->boxhi[w.axis];
  return std::abs(x[w.axis] - plane) - radius;
}

void FixWallVdw::find_near_walls() {
  // Particles whose gap to a wall is below the cut-off plus the skin: until
  // LIGGGHTS re-neighbours none moves half the skin, so no other particle
  // can come within the cut-off, and the particles keep their slots.
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  near_walls_.clear();
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    const double reach = (cut_gap_ > 0.0 ? cut_gap_ : radius[i]) + neighbor->skin;
    for (const Wall &w : walls_)
      if (gap(w, x[i], radius[i]) < reach) {
        near_walls_.push_back(i);
        break;
      }
  }
  found_at_ = neighbor->ncalls;
}

void FixWallVdw::post_force(int /*vflag*/) {
  const liggfoam::CallbackTimer::Scope timed(force_timer_, update->setupflag);
  if (update->setupflag || neighbor->ncalls != found_at_) find_near_walls();
  double **x = atom->x, **f = atom->f;
  const double *radius = atom->radius;
  std::fill(local_total_, local_total_ + 3, 0.0);
  for (const int i : near_walls_) {
    const double cut = cut_gap_ > 0.0 ? cut_gap_ : radius[i];
    for (const Wall &w : walls_) {
      const double g = gap(w, x[i], radius[i]);
      if (g >= cut) continue;
      const double s = std::max(g, h0_);
      const double magnitude = hamaker_ * radius[i] / (6.0 * s * s);
      const double pull = w.side * magnitude;  // towards the wall
      f[i][w.axis] += pull;
      local_total_[w.axis] += pull;
    }
  }
  total_current_ = false;
}

double FixWallVdw::compute_vector(int n) {
  if (!total_current_) {
    MPI_Allreduce(local_total_, total_, 3, MPI_DOUBLE, MPI_SUM, world);
    total_current_ = true;
  }
  return total_[n];
}

}  // namespace liggfoam
