#include "fix_pcdd_drag.h"
#include "restart_record.h"
#include "stop_run.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include "sph_kernel.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggfoam {

FixPcddDrag::FixPcddDrag(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  const std::string style = "fix pcdd/drag";
  GasSpec gas;
  parse_keywords(narg, arg, gas);

  const std::string incomplete = check_drag_choice(drag_);
  if (!incomplete.empty()) error->all(FLERR, (style + ": " + incomplete).c_str());
  if (comm->me == 0) {
    const std::string line = "fix pcdd/drag: drag " + drag_.describe() + "\n";
    if (screen) std::fputs(line.c_str(), screen);
    if (logfile) std::fputs(line.c_str(), logfile);
  }

  if (gas.file.empty()) {
    field_ = std::make_unique<GasField>(gas.velocity, gas.gradp, gas.cell_eps);
  } else {
    try {
      field_ = std::make_unique<GasField>(GasField::from_file(gas.file));
    } catch (const std::exception &e) {
      error->all(FLERR, (style + ": " + e.what()).c_str());
    }
  }

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extscalar = 0;
  extvector = 1;
  peratom_flag = 1;
  size_peratom_cols = N_COLUMNS;
  peratom_freq = 1;
  create_attribute = 1;

  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);  // per-particle columns in restart files
  restart_global = 1;
  restart_peratom = 1;
  for (int i = 0; i < atom->nlocal; ++i) set_arrays(i);
}

void FixPcddDrag::parse_keywords(int narg, char **arg, GasSpec &gas) {
  // The keywords after 'pcdd/drag' (docs/styles/fix_pcdd_drag.md); the gas
  // they name is made once the drag choice is known.
  const std::string style = "fix pcdd/drag";
  auto need = [&](int iarg, int n, const std::string &key) {
    if (iarg + n >= narg)
      error->all(FLERR, (style + ": keyword '" + key + "' needs " + std::to_string(n) + " value(s)").c_str());
  };
  auto positive = [&](double v, const std::string &key) {
    if (!(v > 0.0)) error->all(FLERR, (style + ": " + key + " must be > 0").c_str());
    return v;
  };
  bool saw_alias = false, saw_parts = false;
  for (int iarg = 3; iarg < narg;) {
    const std::string key = arg[iarg];
    if (key == "model" || key == "law" || key == "porosity" || key == "correction") {
      // An older name (model) or the parts of a choice, not both.
      (key == "model" ? saw_alias : saw_parts) = true;
      if (saw_alias && saw_parts)
        error->all(FLERR, (style + ": 'model' is an older name of a whole drag choice; give it or "
                                   "law/porosity/correction, not both").c_str());
      std::string problem;
      iarg = parse_drag_keyword(narg, arg, iarg, drag_, problem);
      if (!problem.empty()) error->all(FLERR, (style + ": " + problem).c_str());
    } else if (key == "rho_g" || key == "mu_g" || key == "h" || key == "eps_min") {
      need(iarg, 1, key);
      const double v = positive(force->numeric(FLERR, arg[iarg + 1]), key);
      if (key == "rho_g") gas_.density = v;
      else if (key == "mu_g") gas_.viscosity = v;
      else if (key == "h") smoothing_length_ = v;
      else eps_min_ = v;
      iarg += 2;
    } else if (key == "lambda") {
      need(iarg, 1, key);
      if (std::strcmp(arg[iarg + 1], "calibrate") == 0) {
        calibrate_ = true;
      } else {
        lambda_ = positive(force->numeric(FLERR, arg[iarg + 1]), key);
        calibrate_ = false;
      }
      iarg += 2;
    } else if (key == "skin") {
      error->all(FLERR, "fix pcdd/drag: 'skin' is retired: the kernel sums bin the particles afresh at every "
                        "update and keep no pair list");
    } else if (key == "every") {
      need(iarg, 1, key);
      every_ = force->inumeric(FLERR, arg[iarg + 1]);
      if (every_ < 1) error->all(FLERR, "fix pcdd/drag: every must be >= 1");
      iarg += 2;
    } else if (key == "mirror") {
      need(iarg, 1, key);
      const std::string value = arg[iarg + 1];
      if (value == "walls") mirror_ = Mirror::walls;
      else if (value == "walls+bottom") mirror_ = Mirror::walls_bottom;
      else if (value == "none") mirror_ = Mirror::none;
      else error->all(FLERR, (style + ": mirror must be walls, walls+bottom or none, got '" + value + "'").c_str());
      iarg += 2;
    } else if (key == "max_overlap") {
      need(iarg, 1, key);
      max_overlap_ = positive(force->numeric(FLERR, arg[iarg + 1]), key);
      iarg += 2;
    } else if (key == "domain") {
      need(iarg, 2, key);
      domain_width_ = positive(force->numeric(FLERR, arg[iarg + 1]), "domain width");
      domain_height_ = positive(force->numeric(FLERR, arg[iarg + 2]), "domain height");
      iarg += 3;
    } else if (key == "gas") {
      need(iarg, 1, key);
      const std::string kind = arg[iarg + 1];
      if (kind == "uniform") {
        need(iarg, 5, "gas uniform");
        gas.velocity[0] = force->numeric(FLERR, arg[iarg + 2]);
        gas.velocity[1] = force->numeric(FLERR, arg[iarg + 3]);
        gas.gradp[0] = force->numeric(FLERR, arg[iarg + 4]);
        gas.gradp[1] = force->numeric(FLERR, arg[iarg + 5]);
        iarg += 6;
        if (iarg < narg && std::strcmp(arg[iarg], "eps") == 0) {
          need(iarg, 1, "eps");
          gas.cell_eps = force->numeric(FLERR, arg[iarg + 1]);
          if (!(gas.cell_eps > 0.0 && gas.cell_eps <= 1.0)) error->all(FLERR, "fix pcdd/drag: gas eps must lie in (0, 1]");
          iarg += 2;
        }
        gas.file.clear();
      } else if (kind == "file") {
        need(iarg, 2, "gas file");
        gas.file = arg[iarg + 2];
        iarg += 3;
      } else {
        error->all(FLERR, (style + ": gas must be 'uniform ux uy dpdx dpdy [eps e]' or 'file PATH', got '" +
                           kind + "'").c_str());
      }
    } else {
      error->all(FLERR, (style + ": unknown keyword '" + key +
                         "' (known: model, law, porosity, correction, rho_g, mu_g, h, lambda, eps_min, every, "
                         "mirror, max_overlap, domain, gas)").c_str());
    }
  }

}

void FixPcddDrag::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  RestartRecord()
      .put(lambda_)
      .put(static_cast<double>(last_update_))
      .put(drag_sum_steps_)
      .put(gas_from_coupling_ ? 1.0 : 0.0)
      .put(update->atime + (update->ntimestep - update->atimestep) * update->dt)
      .put(virtual_count_)
      .write(fp);
}

void FixPcddDrag::restart(char *buf) {
  // A continued run keeps its lambda (no recalibration on other positions)
  // and its schedule of neighbourhood updates.
  RestartRecord in(buf);
  lambda_ = in.get();
  calibrate_ = false;
  last_update_ = static_cast<LAMMPS_NS::bigint>(in.get());
  drag_sum_steps_ = static_cast<int>(in.get());
  gas_from_coupling_ = in.get() != 0.0;
  // LIGGGHTS's restart files keep the step but not the simulated time
  // (read_restart starts it at 0), which the coupling and the feed's flux
  // windows go by.
  update->atime = in.get();
  update->atimestep = update->ntimestep;
  virtual_count_ = in.get();
  continuing_ = true;
}

int FixPcddDrag::pack_restart(int i, double *buf) {
  buf[0] = N_COLUMNS + 1;
  std::memcpy(buf + 1, per_atom_[i], sizeof(double) * N_COLUMNS);
  return N_COLUMNS + 1;
}

void FixPcddDrag::unpack_restart(int nlocal, int nth) {
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; ++k) m += static_cast<int>(extra[nlocal][m]);
  const int stored = static_cast<int>(extra[nlocal][m]) - 1;
  if (stored != N_COLUMNS && stored != N_COLUMNS_BEFORE_CORRECTIONS)
    error->one(FLERR, "fix pcdd/drag: the restart file's per-particle record is not this version's");
  std::memcpy(per_atom_[nlocal], &extra[nlocal][m + 1], sizeof(double) * stored);
  forget_step_columns();
  if (per_atom_[nlocal][EPS] < 0.0) maybe_inserted_ = true;
  if (stored < N_COLUMNS) {
    per_atom_[nlocal][FACTOR_H] = 1.0;
    per_atom_[nlocal][FORCE_CELL_EPS] = per_atom_[nlocal][CELL_EPS];
  }
}

int FixPcddDrag::size_restart(int) { return N_COLUMNS + 1; }

int FixPcddDrag::maxsize_restart() { return N_COLUMNS + 1; }

FixPcddDrag::~FixPcddDrag() {
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(per_atom_);
}

int FixPcddDrag::setmask() { return POST_FORCE | POST_RUN; }

void FixPcddDrag::post_run() {
  liggfoam::report_timers(lmp, "pcdd/drag", {{"neighbourhood", &neighbourhood_timer_}, {"drag", &drag_timer_}});
}

double FixPcddDrag::largest_radius() const {
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) local = std::max(local, atom->radius[i]);
  for (int f = 0; f < modify->nfix; ++f)
    for (int t = 1; t <= atom->ntypes; ++t) local = std::max(local, modify->fix[f]->max_rad(t));
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, world);
  return global;
}

void FixPcddDrag::init() {
  if (!atom->radius_flag) error->all(FLERR, "fix pcdd/drag needs per-particle radius (atom_style granular)");
  if (smoothing_length_ < 0.0) {
    const double rmax = largest_radius();
    if (!(rmax > 0.0))
      error->all(FLERR, "fix pcdd/drag: no particles and no insertion fix: give the smoothing length with 'h'");
    smoothing_length_ = 2.5 * 2.0 * rmax;  // physics.md 1: h = 2.5 d_p
  }
  if (domain_width_ < 0.0) {
    domain_width_ = domain->boxhi[0] - domain->boxlo[0];
    domain_height_ = domain->boxhi[1] - domain->boxlo[1];
  }
  periodic_y_ = domain->yperiodic;
  if (periodic_y_ && comm->nprocs > 1)
    error->all(FLERR, "fix pcdd/drag: a y-periodic box runs on one rank (the kernel sums make their own images "
                      "across the seam)");
  if (periodic_y_ && mirror_ == Mirror::walls_bottom)
    error->all(FLERR, "fix pcdd/drag: mirror walls+bottom needs a bottom wall; a y-periodic box has none");
  if (periodic_y_ && 4.0 * 3.0 * smoothing_length_ > domain->boxhi[1] - domain->boxlo[1])
    error->all(FLERR, "fix pcdd/drag: a y-periodic box must be at least four kernel reaches (12 h) tall");
  // The kernel sum reaches 3h: the ghost atoms of a rank must cover that.
  // For granular atoms LIGGGHTS sends only atoms within half the ghost
  // cut-off plus half the skin of a sub-domain face (comm's "gran opt", it
  // expects contacts only), so the cut-off needed is about twice the reach.
  const double reach = 3.0 * smoothing_length_;
  const double ghost_cut = std::max(neighbor->cutneighmax, comm->cutghostuser);
  const bool granular_halving = domain->triclinic == 0 && atom->radius;
  const double ghost_reach = granular_halving ? 0.5 * (ghost_cut + neighbor->skin) : ghost_cut;
  if (comm->nprocs > 1 && ghost_reach < reach) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "fix pcdd/drag: the kernel reaches 3h = %g m but ghost atoms only %g m; add "
                  "'communicate single vel yes cutoff %g' (twice the reach: LIGGGHTS sends "
                  "granular ghosts within half the cut-off) before the first run",
                  reach, ghost_reach, 2.0 * reach);
    error->all(FLERR, msg);
  }
}

void FixPcddDrag::setup(int vflag) {
  forget_step_columns();  // the group or the atoms may have changed between runs
  if (continuing_) {
    // A continued run: the forces of its first step are those applied at
    // that step, not counted again in the drag sums.
    double **f = atom->f;
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->mask[i] & groupbit)
        for (int k = 0; k < 3; ++k) f[i][k] += per_atom_[i][APPLIED_X + k];
    total_current_ = false;
    return;
  }
  if (calibrate_ && lambda_ < 0.0) calibrate(kernel_sums(mirror_, &virtual_count_));
  post_force(vflag);
}

void FixPcddDrag::calibrate(const std::vector<double> &sums) {
  // physics.md 3.2: mean over the N particles of lambda * sum_j W pi d_j^2 / 6
  // equals eps_ts = (sum_j pi d_j^2 / 6) / (D L), the bed's solid fraction.
  const int *mask = atom->mask;
  // Without the mirror images too, for the log (one more sum, once).
  const std::vector<double> plain = mirror_ == Mirror::none ? sums : kernel_sums(Mirror::none);
  double local[4] = {0, 0, 0, 0};  // sum of sums, count, solid area / d_p, sum of sums without images
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    local[0] += sums[i];
    local[1] += 1.0;
    local[2] += slab_solid_area(atom->radius[i]);
    local[3] += plain[i];
  }
  double global[4];
  MPI_Allreduce(local, global, 4, MPI_DOUBLE, MPI_SUM, world);
  if (global[1] == 0.0 || global[0] == 0.0)
    error->all(FLERR, "fix pcdd/drag: cannot calibrate lambda with no particles in the group; give 'lambda VALUE'");
  const double eps_ts = global[2] / (domain_width_ * domain_height_);
  lambda_ = eps_ts * global[1] / global[0];
  if (comm->me == 0) {
    const char *names[] = {"none", "walls", "walls+bottom"};
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "fix pcdd/drag: lambda = %.15g (calibrated on %.0f particles, eps_ts = %.15g, h = %g m, "
                  "mirror %s: %.0f virtual particles)\n"
                  "fix pcdd/drag: without virtual particles lambda = %.15g\n",
                  lambda_, global[1], eps_ts, smoothing_length_, names[static_cast<int>(mirror_)], virtual_count_,
                  eps_ts * global[1] / global[3]);
    if (screen) std::fputs(msg, screen);
    if (logfile) std::fputs(msg, logfile);
  }
}

void FixPcddDrag::update_neighbourhood(bool only_new) {
  const liggfoam::CallbackTimer::Scope timed(neighbourhood_timer_, update->setupflag);
  const std::vector<double> sums = only_new ? kernel_sums_of_new() : kernel_sums(mirror_, &virtual_count_);
  double **x = atom->x;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double *row = per_atom_[i];
    if (only_new && row[EPS] >= 0.0) continue;
    row[EPS] = std::clamp(1.0 - lambda_ * sums[i], eps_min_, 1.0);
    if (!gas_from_coupling_) {
      const GasSample gas = field_->at(x[i][0], x[i][1]);
      for (int k = 0; k < 3; ++k) {
        row[GAS_UX + k] = gas.velocity[k];
        row[GRADP_X + k] = gas.pressure_gradient[k];
      }
      row[CELL_EPS] = std::max(gas.porosity, eps_min_);
    }
    const double eps = drag_.porosity == DragPorosity::cell ? row[CELL_EPS] : row[EPS];
    const DragFactors factors = drag_.law->prepare(eps);
    row[FACTOR_A] = factors.a;
    row[FACTOR_B] = factors.b;
    row[FACTOR_H] = drag_.correction_factor(eps);
    // Kept with the forces it went into: after an exchange at a step the
    // gas columns already hold the next interval's gas (a snapshot of that
    // step, or of a restart's set-up, would otherwise show either).
    row[FORCE_CELL_EPS] = row[CELL_EPS];
  }
  if (!only_new) last_update_ = update->ntimestep;
  maybe_inserted_ = false;
  forget_step_columns();
}

void FixPcddDrag::post_force(int vflag) {
  // The whole neighbourhood every `every` steps; in between only particles
  // inserted since (so that results do not depend on the rank count).
  if (last_update_ < 0 || update->ntimestep - last_update_ >= every_) {
    update_neighbourhood(false);
  } else if (maybe_inserted_) {
    bool inserted = false;
    for (int i = 0; i < atom->nlocal && !inserted; ++i)
      inserted = (atom->mask[i] & groupbit) && per_atom_[i][EPS] < 0.0;
    if (inserted) update_neighbourhood(true);
    maybe_inserted_ = false;
  }

  {
    const liggfoam::CallbackTimer::Scope timed(drag_timer_, update->setupflag);
    add_drag_forces();
  }
  ++drag_sum_steps_;
  total_current_ = false;
  continuing_ = true;
}

void FixPcddDrag::set_particle_gas(int i, const double velocity[3], const double pressure_gradient[3],
                                   double cell_eps) {
  gas_from_coupling_ = true;
  forget_step_columns();
  double *row = per_atom_[i];
  for (int k = 0; k < 3; ++k) {
    row[GAS_UX + k] = velocity[k];
    row[GRADP_X + k] = pressure_gradient[k];
  }
  row[CELL_EPS] = std::max(cell_eps, eps_min_);
}

void FixPcddDrag::mark_gas_updated() {
  gas_from_coupling_ = true;
  forget_step_columns();
  last_update_ = -1;  // eps_i and the drag factors at the next force evaluation
}

void FixPcddDrag::reset_drag_sums() {
  // The next force evaluation starts the sums afresh (no pass over the atoms).
  drag_sum_steps_ = 0;
}

double FixPcddDrag::compute_scalar() { return lambda_; }

double FixPcddDrag::compute_vector(int n) {
  if (n == 3) return virtual_count_;
  if (!total_current_) {
    double local[3] = {0, 0, 0};
    for (int i = 0; i < atom->nlocal; ++i)
      if (atom->mask[i] & groupbit)
        for (int k = 0; k < 3; ++k) local[k] += per_atom_[i][DRAG_X + k];
    MPI_Allreduce(local, total_drag_, 3, MPI_DOUBLE, MPI_SUM, world);
    total_current_ = true;
  }
  return total_drag_[n];
}

void FixPcddDrag::grow_arrays(int nmax) {
  memory->grow(per_atom_, nmax, N_COLUMNS, "pcdd/drag:per_atom");
  array_atom = per_atom_;
}

void FixPcddDrag::copy_arrays(int i, int j, int /*delflag*/) {
  forget_step_columns();
  std::memcpy(per_atom_[j], per_atom_[i], sizeof(double) * N_COLUMNS);
}

void FixPcddDrag::set_arrays(int i) {
  forget_step_columns();
  maybe_inserted_ = true;
  // A new particle: no neighbourhood yet (eps < 0 asks for an update).
  for (int k = 0; k < N_COLUMNS; ++k) per_atom_[i][k] = 0.0;
  per_atom_[i][EPS] = -1.0;
  per_atom_[i][CELL_EPS] = 1.0;
  per_atom_[i][FACTOR_H] = 1.0;
  per_atom_[i][FORCE_CELL_EPS] = 1.0;
}

int FixPcddDrag::pack_exchange(int i, double *buf) {
  std::memcpy(buf, per_atom_[i], sizeof(double) * N_COLUMNS);
  return N_COLUMNS;
}

int FixPcddDrag::unpack_exchange(int nlocal, double *buf) {
  forget_step_columns();
  std::memcpy(per_atom_[nlocal], buf, sizeof(double) * N_COLUMNS);
  if (per_atom_[nlocal][EPS] < 0.0) maybe_inserted_ = true;  // inserted on its last rank, not yet updated
  return N_COLUMNS;
}

double FixPcddDrag::memory_usage() { return static_cast<double>(atom->nmax) * N_COLUMNS * sizeof(double); }

}  // namespace liggfoam
