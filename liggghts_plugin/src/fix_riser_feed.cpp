#include "fix_riser_feed.h"
#include "restart_record.h"

#include <sstream>

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <sys/stat.h>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "update.h"

#include "fix_pcdd_drag.h"
#include "mpi_gather.h"
#include "stop_run.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggfoam {

FixRiserFeed::FixRiserFeed(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  parse_keywords(narg, arg);
  if (type_ > atom->ntypes)
    error->all(FLERR, ("fix riser/feed: type " + std::to_string(type_) + " does not exist").c_str());

  rng_.seed(seed_);
  restart_global = 1;
  force_reneighbor = 1;
  next_reneighbor = -1;
  nevery = 1;
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extvector = 0;

  if (comm->me == 0) {
    flux_file_ = open_output(flux_path_, "window_start,window_end,mass_removed,particles_removed,G_s");
    if (append_) {
      // continued: the columns of the file as it is
      std::FILE *existing = std::fopen(removal_path_.c_str(), "r");
      char header[256] = "";
      if (existing && std::fgets(header, sizeof header, existing))
        removal_cell_eps_ = std::string(header).find(",cell_eps") != std::string::npos;
      if (existing) std::fclose(existing);
    }
    removal_file_ = open_output(removal_path_, "step,time,id,mass,x,y,vx,vy,cell_eps");
  }
}

void FixRiserFeed::parse_keywords(int narg, char **arg) {
  // The keywords after 'riser/feed' (docs/styles/fix_riser_feed.md).
  auto fail = [&](const std::string &msg) { error->all(FLERR, ("fix riser/feed: " + msg).c_str()); };
  auto need = [&](int iarg, int n, const std::string &key) {
    if (iarg + n >= narg) fail("keyword '" + key + "' needs " + std::to_string(n) + " value(s)");
  };
  for (int iarg = 3; iarg < narg;) {
    const std::string key = arg[iarg];
    if (key == "outlet") {
      need(iarg, 1, key);
      outlet_ = force->numeric(FLERR, arg[iarg + 1]);
      iarg += 2;
    } else if (key == "zone") {
      need(iarg, 2, key);
      zone_lo_ = force->numeric(FLERR, arg[iarg + 1]);
      zone_hi_ = force->numeric(FLERR, arg[iarg + 2]);
      if (!(zone_hi_ > zone_lo_)) fail("zone needs ylo < yhi");
      iarg += 3;
    } else if (key == "mode") {
      need(iarg, 1, key);
      const std::string mode = arg[iarg + 1];
      if (mode == "refill") {
        rate_mode_ = false;
        iarg += 2;
      } else if (mode == "rate") {
        need(iarg, 4, "mode rate");
        rate_count_ = force->inumeric(FLERR, arg[iarg + 2]);
        rate_every_ = force->inumeric(FLERR, arg[iarg + 3]);
        target_ = static_cast<bigint>(force->numeric(FLERR, arg[iarg + 4]));
        if (rate_count_ < 1 || rate_every_ < 1 || target_ < 1)
          fail("mode rate needs N >= 1 particles every M >= 1 steps up to a TARGET >= 1");
        rate_mode_ = true;
        iarg += 5;
      } else {
        fail("mode must be 'refill' or 'rate N M TARGET', got '" + mode + "'");
      }
    } else if (key == "seed") {
      need(iarg, 1, key);
      const int s = force->inumeric(FLERR, arg[iarg + 1]);
      if (s < 1) fail("seed must be a positive integer");
      seed_ = static_cast<unsigned long>(s);
      iarg += 2;
    } else if (key == "diameter" || key == "density" || key == "window") {
      need(iarg, 1, key);
      const double v = force->numeric(FLERR, arg[iarg + 1]);
      if (!(v > 0.0)) fail(key + " must be > 0");
      (key == "diameter" ? diameter_ : key == "density" ? density_ : window_) = v;
      iarg += 2;
    } else if (key == "type" || key == "tries") {
      need(iarg, 1, key);
      const int v = force->inumeric(FLERR, arg[iarg + 1]);
      if (v < 1) fail(key + " must be >= 1");
      (key == "type" ? type_ : tries_) = v;
      iarg += 2;
    } else if (key == "wait") {
      need(iarg, 1, key);
      const int v = force->inumeric(FLERR, arg[iarg + 1]);
      if (v < 0) fail("wait must be >= 0 steps");
      wait_ = v;
      iarg += 2;
    } else if (key == "velocity") {
      need(iarg, 2, key);
      feed_velocity_[0] = force->numeric(FLERR, arg[iarg + 1]);
      feed_velocity_[1] = force->numeric(FLERR, arg[iarg + 2]);
      iarg += 3;
    } else if (key == "flux" || key == "removals") {
      need(iarg, 1, key);
      (key == "flux" ? flux_path_ : removal_path_) = arg[iarg + 1];
      iarg += 2;
    } else if (key == "overwrite" || key == "append") {
      need(iarg, 1, key);
      const std::string v = arg[iarg + 1];
      if (v != "yes" && v != "no") fail(key + " must be yes or no");
      (key == "overwrite" ? overwrite_ : append_) = v == "yes";
      iarg += 2;
    } else {
      fail("unknown keyword '" + key + "' (known: outlet, zone, mode, seed, diameter, density, type, "
           "velocity, window, flux, removals, overwrite, append, tries, wait)");
    }
  }
}

FixRiserFeed::~FixRiserFeed() {
  if (flux_file_) std::fclose(flux_file_);
  if (removal_file_) std::fclose(removal_file_);
}

std::FILE *FixRiserFeed::open_output(const std::string &path, const char *header) {
  struct stat info;
  if (append_) {
    std::FILE *file = std::fopen(path.c_str(), "a");
    if (!file) error->one(FLERR, ("fix riser/feed: cannot append to " + path).c_str());
    return file;
  }
  if (!overwrite_ && stat(path.c_str(), &info) == 0)
    error->one(FLERR, ("fix riser/feed: " + path + " exists and would be overwritten; "
                       "move it away or give 'overwrite yes'").c_str());
  std::FILE *file = std::fopen(path.c_str(), "w");
  if (!file) error->one(FLERR, ("fix riser/feed: cannot write " + path).c_str());
  std::fprintf(file, "%s\n", header);
  std::fflush(file);
  return file;
}

int FixRiserFeed::setmask() { return PRE_EXCHANGE | END_OF_STEP | POST_RUN; }

void FixRiserFeed::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  std::ostringstream state;
  state << rng_;
  RestartRecord()
      .put_text(state.str())
      .put(target_reached_ ? 1.0 : 0.0)
      .put(static_cast<double>(removed_))
      .put(static_cast<double>(fed_))
      .put(feed_top_)
      .put(removed_mass_)
      .put(windows_started_ ? 1.0 : 0.0)
      .put(static_cast<double>(window_index_))
      .put(window_mass_)
      .put(window_count_)
      .put(last_flux_)
      .write(fp);
}

void FixRiserFeed::restart(char *buf) {
  // The feed goes on with the same random sequence and counts.
  RestartRecord in(buf);
  std::istringstream state(in.get_text());
  state >> rng_;
  target_reached_ = in.get() != 0.0;
  removed_ = static_cast<LAMMPS_NS::bigint>(in.get());
  fed_ = static_cast<LAMMPS_NS::bigint>(in.get());
  feed_top_ = in.get();
  removed_mass_ = in.get();
  windows_started_ = in.get() != 0.0;
  window_index_ = static_cast<long>(in.get());
  window_mass_ = in.get();
  window_count_ = static_cast<int>(in.get());
  last_flux_ = in.get();
}

void FixRiserFeed::post_run() {
  liggfoam::report_timers(lmp, "riser/feed", {{"outlet and feed", &exchange_timer_}, {"end of step", &step_timer_}});
}

void FixRiserFeed::init() {
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "fix riser/feed needs per-particle radius and mass (atom_style granular)");
  if (atom->map_style == 0)
    error->all(FLERR, "fix riser/feed needs an atom map ('atom_modify map array')");
  if (outlet_ < 0.0) outlet_ = domain->boxhi[1];
  drag_ = dynamic_cast<FixPcddDrag *>(modify->find_fix_style("pcdd/drag", 0));
  if (zone_lo_ < 0.0) {
    zone_lo_ = domain->boxlo[1];
    zone_hi_ = outlet_;
  }
  // Size of fed particles: the group's largest, unless given.
  double local[2] = {0.0, 0.0};
  for (int i = 0; i < atom->nlocal; ++i)
    if (atom->mask[i] & groupbit) {
      local[0] = std::max(local[0], 2.0 * atom->radius[i]);
      local[1] = std::max(local[1], atom->density[i]);
    }
  double global[2];
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, world);
  if (diameter_ < 0.0) diameter_ = global[0];
  if (density_ < 0.0) density_ = global[1];
  if (!(diameter_ > 0.0 && density_ > 0.0))
    error->all(FLERR, "fix riser/feed: no particles to take the feed size from: give 'diameter' and 'density'");
  if (zone_hi_ - zone_lo_ < diameter_)
    error->all(FLERR, "fix riser/feed: the feed zone is lower than one particle diameter; give 'zone ylo yhi'");
  if (!windows_started_) {
    window_index_ = static_cast<long>(std::floor(now() / window_));
    windows_started_ = true;
  }
}

double FixRiserFeed::now() const {
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

bool FixRiserFeed::insertion_due() const {
  return rate_mode_ && !target_reached_ && update->ntimestep % rate_every_ == 0;
}

void FixRiserFeed::setup_pre_exchange() {
  // A run's set-up exchange deletes every particle outside the box, and the
  // outlet is the box top: one that crossed in the last step of the run
  // before (a checkpoint's segment) goes out through the outlet here,
  // counted and fed back, as at any other step. No rate insertion here: the
  // rate counts steps, and a set-up is not one.
  next_reneighbor = update->ntimestep + 1;  // check the first step
  const liggfoam::CallbackTimer::Scope timed(exchange_timer_, update->setupflag);
  exchange_particles(false);
}

void FixRiserFeed::end_of_step() {
  const liggfoam::CallbackTimer::Scope timed(step_timer_, update->setupflag);
  // Ask for a reneighbouring step (where atoms may be removed and added) at
  // the next step if an insertion is due, or if a particle crossed `wait`
  // steps ago: until then it waits for LIGGGHTS's own next re-neighbouring
  // (one every few tens of steps in a riser), so that the outlet does not
  // add one for every crossing (each builds every neighbour list). Every
  // rank must agree.
  int local = 0;
  for (int i = 0; i < atom->nlocal && !local; ++i)
    if ((atom->mask[i] & groupbit) && atom->x[i][1] > outlet_) local = 1;
  int any = 0;
  MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, world);
  if (any && first_crossing_ < 0) first_crossing_ = update->ntimestep;
  const bool due = rate_mode_ && !target_reached_ && (update->ntimestep + 1) % rate_every_ == 0;
  const bool waited = any && update->ntimestep - first_crossing_ >= wait_;
  if (waited || due) next_reneighbor = update->ntimestep + 1;
  close_windows_until(now());
}

void FixRiserFeed::close_windows_until(double time) {
  // Write every window that ended at or before `time`.
  while ((window_index_ + 1) * window_ <= time + 1e-12 * window_) {
    const double start = window_index_ * window_, end = start + window_;
    const double width = domain->boxhi[0] - domain->boxlo[0];
    const double thickness = domain->boxhi[2] - domain->boxlo[2];
    last_flux_ = window_mass_ / (window_ * width * thickness);
    if (flux_file_) {
      std::fprintf(flux_file_, "%.17g,%.17g,%.17g,%d,%.17g\n", start, end, window_mass_, window_count_, last_flux_);
      std::fflush(flux_file_);
    }
    ++window_index_;
    window_mass_ = 0.0;
    window_count_ = 0;
  }
}

int FixRiserFeed::remove_crossed() {
  // Local removals, from the end so that the copy-down keeps indices valid.
  constexpr int fields = 7;  // id, mass, x, y, vx, vy, cell porosity (1 without fix pcdd/drag)
  std::vector<double> records;
  double **x = atom->x, **v = atom->v;
  for (int i = atom->nlocal - 1; i >= 0; --i) {
    if (!(atom->mask[i] & groupbit) || x[i][1] <= outlet_) continue;
    records.insert(records.end(), {static_cast<double>(atom->tag[i]), atom->rmass[i], x[i][0], x[i][1],
                                   v[i][0], v[i][1], drag_ ? drag_->cell_porosity(i) : 1.0});
    atom->avec->copy(atom->nlocal - 1, i, 1);
    atom->nlocal--;
  }
  // Gather on rank 0 to write them in id order (the same file for any rank count).
  const std::vector<double> all = gather_on_root(records, world);
  int nremoved = 0;
  double mass = 0.0;
  if (comm->me == 0) {
    const int n = static_cast<int>(all.size() / fields);
    std::vector<int> order(n);
    for (int k = 0; k < n; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return all[fields * a] < all[fields * b]; });
    const double t = now();
    for (int k : order) {
      const double *r = &all[fields * k];
      mass += r[1];
      if (!removal_file_) continue;
      std::fprintf(removal_file_, BIGINT_FORMAT ",%.17g,%.0f,%.17g,%.17g,%.17g,%.17g,%.17g",
                   update->ntimestep, t, r[0], r[1], r[2], r[3], r[4], r[5]);
      if (removal_cell_eps_) std::fprintf(removal_file_, ",%.17g", r[6]);
      std::fputc('\n', removal_file_);
    }
    if (removal_file_ && n) std::fflush(removal_file_);
    nremoved = n;
  }
  MPI_Bcast(&nremoved, 1, MPI_INT, 0, world);
  MPI_Bcast(&mass, 1, MPI_DOUBLE, 0, world);
  removed_ += nremoved;
  removed_mass_ += mass;
  window_mass_ += mass;
  window_count_ += nremoved;
  return nremoved;
}

void FixRiserFeed::place_fed(bigint count, const std::vector<double> &all, double band_limit,
                             std::vector<double> &placed, std::string &failure, int &beyond) {
  // Rank 0 draws the positions, so the result does not depend on the ranks.
  // The zone is searched in bands of one diameter from the bottom up: a
  // particle goes to a random free position of the lowest band where one
  // of `tries` random positions is free (the bands below it had none). A
  // band reaching above band_limit ends the search with `beyond` set.
  const double radius = 0.5 * diameter_;
  const double xlo = domain->boxlo[0] + radius, xhi = domain->boxhi[0] - radius;
  const double ylo = zone_lo_ + radius, yhi = zone_hi_ - radius;
  // Occupied places sorted by height: a band tests only its neighbours.
  std::vector<std::array<double, 3>> occupied(all.size() / 3);
  double rmax = radius;
  for (size_t k = 0; k < occupied.size(); ++k) {
    occupied[k] = {all[3 * k], all[3 * k + 1], all[3 * k + 2]};
    rmax = std::max(rmax, all[3 * k + 2]);
  }
  std::sort(occupied.begin(), occupied.end());
  const double reach_max = radius + rmax;
  std::uniform_real_distribution<double> ux(xlo, xhi), unit(0.0, 1.0);
  auto is_free = [&](double px, double py) {
    auto it = std::lower_bound(occupied.begin(), occupied.end(), std::array<double, 3>{py - reach_max, -1e300, 0.0});
    for (; it != occupied.end() && (*it)[0] < py + reach_max; ++it) {
      const double dx = px - (*it)[1], dy = py - (*it)[0], reach = radius + (*it)[2];
      if (dx * dx + dy * dy < reach * reach) return false;
    }
    return true;
  };
  double band = ylo;  // bottom of the lowest band that may have room
  for (bigint n = 0; n < count; ++n) {
    bool found = false;
    while (!found && band <= yhi) {
      const double top = std::min(band + diameter_, yhi);
      if (top > band_limit) {
        beyond = 1;
        return;
      }
      for (int t = 0; t < tries_ && !found; ++t) {
        const double px = ux(rng_), py = band + (top - band) * unit(rng_);
        if (!is_free(px, py)) continue;
        placed.insert(placed.end(), {px, py});
        const std::array<double, 3> row{py, px, radius};
        occupied.insert(std::upper_bound(occupied.begin(), occupied.end(), row), row);
        found = true;
      }
      if (!found) band += diameter_;
    }
    if (!found) {
      char msg[400];
      std::snprintf(msg, sizeof msg,
                    "fix riser/feed, step " BIGINT_FORMAT ": no free place for fed particle %lld of %lld in the "
                    "feed zone y = %g to %g m (%d random positions tried in each band of one diameter, %zu "
                    "particles there): the zone is full; give a taller 'zone' or fewer particles",
                    update->ntimestep, static_cast<long long>(n + 1), static_cast<long long>(count), zone_lo_,
                    zone_hi_, tries_, occupied.size());
      failure = msg;
      return;
    }
  }
}

void FixRiserFeed::feed(bigint count) {
  const double radius = 0.5 * diameter_;
  const double zmid = 0.5 * (domain->boxlo[2] + domain->boxhi[2]);

  // The particles near the places to search, from all ranks, as (y, x,
  // radius) rows: first those of the zone's lowest part, up to 16 diameters
  // above the highest place fed so far (a gather and sort of the whole zone,
  // the whole riser by default, for every fed particle would cost more than
  // the search); the whole zone only if a particle finds no room there, with
  // the random sequence started again, so the places are the same either way.
  const double lower_part = std::min(zone_hi_, std::max(feed_top_ + radius, zone_lo_) + 16.0 * diameter_);
  const std::mt19937_64 rng_before = rng_;
  std::vector<double> placed;
  std::string failure;
  for (int pass = 0; pass < 2; ++pass) {
    const double searched_top = pass == 0 ? lower_part : zone_hi_;
    std::vector<double> near;
    double **x = atom->x;
    for (int i = 0; i < atom->nlocal; ++i)
      if (x[i][1] > zone_lo_ - 2.0 * radius - atom->radius[i] &&
          x[i][1] < searched_top + 2.0 * radius + atom->radius[i])
        near.insert(near.end(), {x[i][1], x[i][0], atom->radius[i]});
    const std::vector<double> all = gather_on_all(near, world);
    // A band whose top lies above this is beyond the particles gathered.
    const double band_limit = searched_top < zone_hi_ ? searched_top - radius : HUGE_VAL;
    int beyond = 0;
    if (comm->me == 0) place_fed(count, all, band_limit, placed, failure, beyond);
    MPI_Bcast(&beyond, 1, MPI_INT, 0, world);
    if (!beyond) break;
    if (comm->me == 0) {
      rng_ = rng_before;
      placed.clear();
    }
  }

  int failed = failure.empty() ? 0 : 1;
  MPI_Bcast(&failed, 1, MPI_INT, 0, world);
  if (failed) {
    if (comm->me == 0) stop_run_here(lmp, FLERR, failure);
    MPI_Barrier(world);  // rank 0 aborts
  }
  int nplaced = static_cast<int>(placed.size() / 2);
  MPI_Bcast(&nplaced, 1, MPI_INT, 0, world);
  placed.resize(2 * nplaced);
  MPI_Bcast(placed.data(), 2 * nplaced, MPI_DOUBLE, 0, world);

  for (int f = 0; f < modify->nfix; ++f) modify->fix[f]->pre_set_arrays();
  for (int n = 0; n < nplaced; ++n) {
    double pos[3] = {placed[2 * n], placed[2 * n + 1], zmid};
    feed_top_ = std::max(feed_top_, pos[1]);
    if (pos[0] < domain->sublo[0] || pos[0] >= domain->subhi[0] || pos[1] < domain->sublo[1] ||
        pos[1] >= domain->subhi[1] || pos[2] < domain->sublo[2] || pos[2] >= domain->subhi[2])
      continue;  // another rank owns this position
    atom->avec->create_atom(type_, pos);
    const int m = atom->nlocal - 1;
    atom->mask[m] = 1 | groupbit;
    atom->v[m][0] = feed_velocity_[0];
    atom->v[m][1] = feed_velocity_[1];
    atom->v[m][2] = 0.0;
    atom->omega[m][0] = atom->omega[m][1] = atom->omega[m][2] = 0.0;
    atom->radius[m] = radius;
    atom->density[m] = density_;
    atom->rmass[m] = 4.0 / 3.0 * M_PI * radius * radius * radius * density_;
    for (int f = 0; f < modify->nfix; ++f)
      if (modify->fix[f]->create_attribute) modify->fix[f]->set_arrays(m);
  }
  fed_ += nplaced;
  if (nplaced > 0) {
    atom->natoms += nplaced;
    atom->tag_extend();
  }
}

void FixRiserFeed::pre_exchange() {
  const liggfoam::CallbackTimer::Scope timed(exchange_timer_, update->setupflag);
  // Runs at every reneighbouring step (all ranks): a particle above the
  // outlet must go now, before the exchange would drop it as lost.
  if (next_reneighbor == update->ntimestep) next_reneighbor = -1;
  exchange_particles(true);
}

void FixRiserFeed::exchange_particles(bool rate_insertion) {
  const int nremoved = remove_crossed();
  first_crossing_ = -1;
  if (nremoved > 0) atom->natoms -= nremoved;

  // Every particle removed is fed back (the count holds); in rate mode N
  // more every M steps until the target, never past it.
  bigint count = nremoved;
  if (rate_insertion && insertion_due()) {
    const bigint after = atom->natoms + nremoved;
    if (after < target_) count += std::min<bigint>(rate_count_, target_ - after);
  }
  if (count > 0) feed(count);
  // From the target on, as in refill mode (physics.md 2).
  if (rate_mode_ && !target_reached_ && atom->natoms >= target_) target_reached_ = true;
  if (nremoved > 0 || count > 0) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }
}

double FixRiserFeed::compute_vector(int i) {
  switch (i) {
    case 0: return static_cast<double>(removed_);
    case 1: return static_cast<double>(fed_);
    case 2: return removed_mass_;
    case 3: return feed_top_;
    default: return last_flux_;
  }
}

}  // namespace liggfoam
