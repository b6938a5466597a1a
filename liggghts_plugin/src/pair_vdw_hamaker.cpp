#include "pair_vdw_hamaker.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "fix.h"
#include "neigh_list.h"
#include "neighbor.h"

using namespace LAMMPS_NS;

namespace liggfoam {

PairVdwHamaker::PairVdwHamaker(LAMMPS *lmp) : Pair(lmp) {
  single_enable = 0;
  restartinfo = 1;
}

PairVdwHamaker::~PairVdwHamaker() {
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairVdwHamaker::allocate() {
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) setflag[i][j] = 0;
}

void PairVdwHamaker::settings(int narg, char **arg) {
  if (narg < 1)
    error->all(FLERR, "Illegal pair_style vdw/hamaker command: expected the Hamaker constant [J]");
  hamaker_ = force->numeric(FLERR, arg[0]);
  if (!(hamaker_ > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: Hamaker constant must be > 0");
  for (int iarg = 1; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg)
      error->all(FLERR, ("pair_style vdw/hamaker: keyword '" + key + "' needs a value").c_str());
    const double value = force->numeric(FLERR, arg[iarg + 1]);
    if (key == "h0") {
      if (!(value > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: h0 must be > 0");
      h0_ = value;
    } else if (key == "cutgap") {
      if (!(value > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: cutgap must be > 0");
      cut_gap_ = value;
      cut_gap_given_ = true;
    } else {
      error->all(FLERR, ("pair_style vdw/hamaker: unknown keyword '" + key +
                         "' (known: h0, cutgap)").c_str());
    }
  }
  if (!(h0_ > 0.0))
    error->all(FLERR, "pair_style vdw/hamaker: give h0, the minimum separation that caps the force [m]");
}

void PairVdwHamaker::write_restart_settings(FILE *fp) {
  const double values[4] = {hamaker_, h0_, cut_gap_, cut_gap_given_ ? 1.0 : 0.0};
  std::fwrite(values, sizeof(double), 4, fp);
}

void PairVdwHamaker::read_restart_settings(FILE *fp, int, int) {
  // Without them a run continued from a restart file would have H_a = 0.
  double values[4] = {0.0, 0.0, 0.0, 0.0};
  if (comm->me == 0 && std::fread(values, sizeof(double), 4, fp) != 4)
    error->one(FLERR, "pair vdw/hamaker: restart file cut short");
  MPI_Bcast(values, 4, MPI_DOUBLE, 0, world);
  hamaker_ = values[0];
  h0_ = values[1];
  cut_gap_ = values[2];
  cut_gap_given_ = values[3] != 0.0;
}

void PairVdwHamaker::coeff(int narg, char **arg) {
  if (narg != 2)
    error->all(FLERR, "pair_coeff for vdw/hamaker takes the two type ranges only (the "
                      "constants are pair_style arguments)");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  force->bounds(arg[0], atom->ntypes, ilo, ihi);
  force->bounds(arg[1], atom->ntypes, jlo, jhi);
  int count = 0;
  for (int i = ilo; i <= ihi; ++i)
    for (int j = std::max(jlo, i); j <= jhi; ++j) {
      setflag[i][j] = 1;
      ++count;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients (vdw/hamaker)");
}

double PairVdwHamaker::largest_radius() const {
  // Particles present now, and those that insertion fixes will add later
  // (as pair gran sizes its own cut-off).
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) local = std::max(local, atom->radius[i]);
  for (int f = 0; f < modify->nfix; ++f) {
    if (!modify->fix[f]->use_rad_for_cut_neigh_and_ghost()) continue;
    for (int t = 1; t <= atom->ntypes; ++t) local = std::max(local, modify->fix[f]->max_rad(t));
  }
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, world);
  return global;
}

void PairVdwHamaker::init_style() {
  if (!atom->radius_flag)
    error->all(FLERR, "pair vdw/hamaker needs per-particle radius (atom_style granular or sphere)");
  max_radius_ = largest_radius();
  if (!(max_radius_ > 0.0))
    error->all(FLERR, "pair vdw/hamaker: no particles and no insertion fix, cannot size the cut-off");
  if (!cut_gap_given_) cut_gap_ = max_radius_;
  if (cut_gap_ <= h0_)
    error->all(FLERR, "pair vdw/hamaker: cutgap must be larger than h0");
  // No LIGGGHTS list: the style keeps its own (near_pair_list.h), renewed
  // whenever LIGGGHTS re-neighbours.
  pairs_built_at_ = -1;
}

double PairVdwHamaker::init_one(int i, int j) {
  // The neighbour list must hold every pair whose gap is below cutgap:
  // centre distance up to two of the largest radii plus that gap.
  return 2.0 * max_radius_ + cut_gap_;
}

void PairVdwHamaker::compute(int eflag, int vflag) {
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = eflag_global = eflag_atom = 0;

  const double *x = atom->x[0];  // LAMMPS's per-atom arrays are contiguous rows
  double *f = atom->f[0];
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  if (neighbor->ncalls != pairs_built_at_) {
    // Pairs that can come within cutgap before the next re-neighbouring:
    // LIGGGHTS re-neighbours before any atom has moved half the skin.
    pairs_.build(x, radius, nlocal, nlocal + atom->nghost, cut_gap_ + neighbor->skin);
    pairs_built_at_ = neighbor->ncalls;
  }

  // Branch-free: whether a listed pair is within the cut-off is data that
  // a branch mispredicts about half the time; a pair beyond it adds zero.
  const int *first = pairs_.first(), *second = pairs_.second();
  const std::size_t both_owned = pairs_.both_owned(), count = pairs_.size();
  const double coefficient = hamaker_ / 6.0, cut_gap = cut_gap_, h0 = h0_;
  // H_a R_eff / (6 s^2) along the line of centres (over r for the unit
  // vector); negative: attraction.
  auto pair_force = [&](int i, int j, double delta[3]) {
    for (int d = 0; d < 3; ++d) delta[d] = x[3 * i + d] - x[3 * j + d];
    const double r = std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]);
    const double ri = radius[i], rj = radius[j];
    const double gap = r - ri - rj;
    const double s = std::max(gap, h0);
    const double inside = static_cast<double>((gap < cut_gap) & (r > 0.0));
    return -inside * coefficient * ri * rj / ((ri + rj) * s * s * (r > 0.0 ? r : 1.0));
  };
  for (std::size_t k = 0; k < count; ++k) {
    const int i = first[k], j = second[k];
    double delta[3];
    const double fpair = pair_force(i, j, delta);
    // An owned-ghost pair is listed on both owners (no newton): a ghost's
    // force is its owner's to add.
    const double own = k < both_owned ? 1.0 : 0.0;
    for (int d = 0; d < 3; ++d) {
      f[3 * i + d] += delta[d] * fpair;
      f[3 * j + d] -= own * delta[d] * fpair;
    }
  }
  // Virial only (LIGGGHTS has no thermo keyword for the pair energy).
  if (evflag)
    for (std::size_t k = 0; k < count; ++k) {
      double delta[3];
      const double fpair = pair_force(first[k], second[k], delta);
      if (fpair != 0.0) ev_tally(first[k], second[k], nlocal, 0, 0.0, 0.0, fpair, delta[0], delta[1], delta[2]);
    }

  if (vflag_fdotr) virial_fdotr_compute();
}

}  // namespace liggfoam
