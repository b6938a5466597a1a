#include "fix_couple_socket.h"
#include "restart_record.h"
#include "stop_run.h"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "output.h"
#include "signal_handling.h"
#include "update.h"

#include "fix_pcdd_drag.h"
#include "mpi_gather.h"

using namespace LAMMPS_NS;
using namespace LAMMPS_NS::FixConst;

namespace liggfoam {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

FixCoupleSocket::FixCoupleSocket(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg) {
  auto bad = [&](const std::string &msg) { error->all(FLERR, ("fix couple/socket: " + msg).c_str()); };
  if (narg < 4) bad("expected an address (unix:PATH or tcp:HOST:PORT)");
  address_ = arg[3];
  try {
    protocol::Address::parse(address_);
  } catch (const protocol::ProtocolError &e) {
    bad(e.what());
  }
  for (int iarg = 4; iarg < narg;) {
    const std::string key = arg[iarg];
    auto need = [&](int n) { if (iarg + n >= narg) bad("keyword '" + key + "' needs " + std::to_string(n) + " value(s)"); };
    if (key == "drag") {
      need(1);
      drag_id_ = arg[iarg + 1];
      iarg += 2;
    } else if (key == "grid") {
      need(2);
      grid_[0] = force->inumeric(FLERR, arg[iarg + 1]);
      grid_[1] = force->inumeric(FLERR, arg[iarg + 2]);
      if (grid_[0] < 1 || grid_[1] < 1) bad("grid needs nx, ny >= 1");
      iarg += 3;
    } else if (key == "interval") {
      need(1);
      interval_ = force->inumeric(FLERR, arg[iarg + 1]);
      if (interval_ < 1) bad("interval must be >= 1");
      iarg += 2;
    } else if (key == "timeout") {
      need(1);
      timeout_ = force->numeric(FLERR, arg[iarg + 1]);
      if (!(timeout_ > 0)) bad("timeout must be > 0");
      iarg += 2;
    } else if (key == "schedule") {
      need(1);
      const std::string value = arg[iarg + 1];
      if (value != "lockstep" && value != "overlapped")
        bad("schedule must be 'lockstep' or 'overlapped', not '" + value + "'");
      overlapped_ = value == "overlapped";
      iarg += 2;
    } else if (key == "capacity") {
      need(1);
      capacity_ = static_cast<long>(force->numeric(FLERR, arg[iarg + 1]));
      if (capacity_ < 1) bad("capacity must be >= 1");
      iarg += 2;
    } else if (key == "stop") {
      need(2);
      stop_file_ = arg[iarg + 1];
      stop_restart_ = arg[iarg + 2];
      if (stop_restart_.find('*') == std::string::npos) bad("the stop restart file name needs a '*' for the step");
      iarg += 3;
    } else {
      bad("unknown keyword '" + key + "' (known: drag, grid, interval, timeout, capacity, schedule, stop)");
    }
  }
  if (drag_id_.empty()) bad("needs 'drag ID' of the fix pcdd/drag to fill");
  if (grid_[0] == 0) bad("needs 'grid NX NY' of the CFD grid (checked against the CFD side)");
  restart_global = 1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  nevery = 1;
}

FixCoupleSocket::~FixCoupleSocket() { say_end(); }

void FixCoupleSocket::say_end() {
  // The run is over: tell the CFD side and wait for its END (it writes its
  // final state first).
  if (channel_) {
    try {
      protocol::Frame end;
      end.kind = protocol::Kind::end;
      end.step = exchanges_;
      channel_->send(end);
      protocol::Frame reply = channel_->receive("END after the last exchange");
      // Overlapped: the gas of the last exchange's particles is still on its
      // way (the run ended before it was needed).
      if (overlapped_ && reply.kind == protocol::Kind::cfd_to_dem && reply.step == exchanges_)
        reply = channel_->receive("END after the last exchange");
      if (reply.kind != protocol::Kind::end && screen)
        std::fprintf(screen, "fix couple/socket: the CFD side answered END with %s\n", protocol::kind_name(reply.kind));
    } catch (const protocol::ProtocolError &e) {
      if (screen) std::fprintf(screen, "fix couple/socket: at the end of the run: %s\n", e.what());
    }
    channel_.reset();
  }
}

int FixCoupleSocket::setmask() { return END_OF_STEP; }

void FixCoupleSocket::fail(const std::string &message) {
  // Root only: tell the peer, then stop every rank.
  const std::string text = "fix couple/socket, step " + std::to_string(update->ntimestep) + ": " + message;
  if (channel_) channel_->send_error(exchanges_ + 1, text);
  channel_.reset();
  stop_run_here(lmp, FLERR, text);
}

void FixCoupleSocket::init() {
  // After a requested stop the next command that initialises (the
  // periodic write_restart or run) ends the input instead; the driver
  // then writes the stop's restart file (liggfoam::RequestedStop).
  // A SIGINT/SIGTERM to LIGGGHTS (stock handling: the run ends after the
  // step) ends the input the same way, without a restart file: the next
  // commands' checkpoints would be named for steps the run did not reach.
  if ((stop_step_ >= 0 || SignalHandler::request_quit) && !requested_stop().writing) throw RunStopped();
  const int ifix = modify->find_fix(drag_id_.c_str());
  if (ifix < 0) error->all(FLERR, ("fix couple/socket: no fix with ID '" + drag_id_ + "'").c_str());
  drag_ = dynamic_cast<FixPcddDrag *>(modify->fix[ifix]);
  if (!drag_) error->all(FLERR, ("fix couple/socket: fix '" + drag_id_ + "' is not a pcdd/drag").c_str());
  if (atom->map_style == 0) error->all(FLERR, "fix couple/socket needs 'atom_modify map array'");
}

void FixCoupleSocket::handshake() {
  protocol::Hello mine;
  mine.side = "dem";
  mine.dem_dt = update->dt;
  mine.cfd_dt = update->dt * interval_;
  mine.interval = interval_;
  for (int k = 0; k < 3; ++k) {
    mine.domain[2 * k] = domain->boxlo[k];
    mine.domain[2 * k + 1] = domain->boxhi[k];
  }
  mine.grid[0] = grid_[0];
  mine.grid[1] = grid_[1];
  mine.capacity = capacity_;
  mine.sends = protocol::kDemSends;
  mine.schedule = overlapped_ ? "overlapped" : "lockstep";
  mine.transport = protocol::Address::parse(address_).tcp ? "stream" : "shm";
  int ok = 1;
  std::string problem;
  if (comm->me == 0) {
    try {
      channel_ = std::make_unique<protocol::Channel>(protocol::Channel::connect(address_, "CFD side", timeout_));
      channel_->send(mine.frame());
      const protocol::Hello theirs = protocol::Hello::from(channel_->receive("the CFD side's HELLO"));
      problem = protocol::mismatch(mine, theirs);
      if (!problem.empty()) problem = "handshake refused: " + problem;
      else if (protocol::both_share(mine, theirs)) channel_->share(frame_bytes(capacity_), "liggfoam-dem-to-cfd");
    } catch (const protocol::ProtocolError &e) {
      problem = e.what();
    }
    if (!problem.empty()) ok = 0;
    if (!ok) fail(problem);
    const std::string line = "fix couple/socket: connected to the CFD side at " + address_ +
                             (channel_->shared() ? " (frames in shared memory)" : " (frames through the socket)");
    if (screen) std::fprintf(screen, "%s\n", line.c_str());
    if (logfile) std::fprintf(logfile, "%s\n", line.c_str());
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  connected_ = true;
  // A run continued from a restart file, overlapped: the CFD side, started
  // from its time folder, answers the first exchange at the particles it
  // gets with it (it has not those of the exchange before).
  answer_for_sent_ = overlapped_ && exchanges_ > 0;
}

void FixCoupleSocket::write_restart(FILE *fp) {
  if (comm->me != 0) return;
  RestartRecord().put(static_cast<double>(exchanges_)).put(static_cast<double>(last_exchange_step_)).write(fp);
}

void FixCoupleSocket::restart(char *buf) {
  RestartRecord in(buf);
  exchanges_ = static_cast<long>(in.get());
  last_exchange_step_ = static_cast<LAMMPS_NS::bigint>(in.get());
}

void FixCoupleSocket::setup(int /*vflag*/) {
  if (!connected_) handshake();
  if (update->ntimestep % interval_ == 0 && last_exchange_step_ != update->ntimestep) exchange();
}

void FixCoupleSocket::end_of_step() {
  // Exchange at every multiple of the interval except the run's last step:
  // the gas is then advanced exactly to the end of the DEM run.
  const bigint step = update->ntimestep;
  const bool exchange_step = step % interval_ == 0 && step != update->laststep;
  if (exchange_step && stop_step_ < 0 && stop_requested() && step + 1 < update->laststep) {
    // Stop at the next step (after its output), before any exchange there.
    stop_step_ = step + 1;
    output->next_thermo = stop_step_;  // the log's last row is the stop's step
    output->next = std::min(output->next, stop_step_);
  }
  if (step == stop_step_) {
    stop_after_this_step();
    return;
  }
  if (exchange_step) exchange();
}

bool FixCoupleSocket::stop_requested() {
  // The root looks (one access() per exchange), every rank follows.
  if (stop_file_.empty()) return false;
  int requested = 0;
  if (comm->me == 0) requested = access(stop_file_.c_str(), F_OK) == 0;
  if (comm->nprocs > 1) MPI_Bcast(&requested, 1, MPI_INT, 0, world);
  return requested != 0;
}

void FixCoupleSocket::stop_after_this_step() {
  // The restart file is written once the run has ended (by the driver,
  // with write_restart: between runs LIGGGHTS packs the contact histories
  // of this step). The CFD side writes its time folder when it gets END.
  std::string name = stop_restart_;
  name.replace(name.find('*'), 1, std::to_string(update->ntimestep));
  requested_stop().restart_file = name;
  requested_stop().message = "fix couple/socket: stopped on request (" + stop_file_ + ") at step " +
                             std::to_string(update->ntimestep) + ", restart file " + name;
  SignalHandler::request_quit = true;  // LIGGGHTS ends the run after this step's output
}

size_t FixCoupleSocket::frame_bytes(long n) {
  return protocol::FrameBuilder::size_of({{"id", 1, n}, {"x", 3, n}, {"v", 3, n}, {"radius", 1, n}, {"force", 3, n}});
}

void FixCoupleSocket::rank_by_id(const int64_t *ids, long n) {
  // The place of each particle in increasing id order: ids are unique, so a
  // table indexed by id ranks them in one pass (no sort) while the id range
  // stays within a few times the count; a sparse range (the ids of many
  // removed particles) is sorted instead.
  place_.resize(n);
  long lo = 0, hi = -1;
  for (long k = 0; k < n; ++k) {
    const long id = static_cast<long>(ids[k]);
    lo = k == 0 ? id : std::min(lo, id);
    hi = k == 0 ? id : std::max(hi, id);
  }
  if (n > 0 && hi - lo < 8 * n + 1024) {
    rank_of_id_.assign(hi - lo + 1, 0);
    for (long k = 0; k < n; ++k) rank_of_id_[static_cast<long>(ids[k]) - lo] = 1;
    long next = 0;
    for (long &r : rank_of_id_) {
      const long present = r;
      r = next;
      next += present;
    }
    for (long k = 0; k < n; ++k) place_[k] = rank_of_id_[static_cast<long>(ids[k]) - lo];
  } else {
    std::vector<long> order(n);
    for (long k = 0; k < n; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](long a, long b) { return ids[a] < ids[b]; });
    for (long k = 0; k < n; ++k) place_[order[k]] = k;
  }
}

void FixCoupleSocket::pack_particles(int64_t step, double time) {
  // DEM_TO_CFD in id order, written where it is sent from (the shared
  // region, or the channel's buffer). One rank reads the atoms straight
  // into the frame; several gather rows on the root first.
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  long n = 0;
  if (comm->nprocs == 1) {
    local_ids_.clear();
    for (int i = 0; i < nlocal; ++i)
      if (mask[i] & groupbit) local_ids_.push_back(atom->tag[i]);
    n = static_cast<long>(local_ids_.size());
  } else {
    local_rows_.clear();
    for (int i = 0; i < nlocal; ++i) {
      if (!(mask[i] & groupbit)) continue;
      double drag[3];
      drag_->mean_drag(i, drag);
      local_rows_.insert(local_rows_.end(), {static_cast<double>(atom->tag[i]), atom->x[i][0], atom->x[i][1],
                                             atom->x[i][2], atom->v[i][0], atom->v[i][1], atom->v[i][2],
                                             atom->radius[i], drag[0], drag[1], drag[2]});
    }
    gather_on_root(local_rows_, world, all_rows_);
    n = static_cast<long>(all_rows_.size() / kRow);
  }
  if (comm->me != 0) {
    drag_->reset_drag_sums();
    return;
  }
  if (n > capacity_) fail("the group holds " + std::to_string(n) + " particles, above the capacity " +
                          std::to_string(capacity_) + " announced to the CFD side");

  const size_t bytes = frame_bytes(n);
  // Lockstep: the peer has read the previous frame before it answers, so one
  // half serves (a smaller footprint in the cache); overlapped: by parity.
  uint8_t *buffer = channel_->outgoing(overlapped_ ? step : 0, bytes);
  protocol::FrameBuilder frame(buffer, bytes, protocol::Kind::dem_to_cfd, step, time, n);
  int64_t *ids = frame.ints("id", 1, n);
  double *xs = frame.reals("x", 3, n), *vs = frame.reals("v", 3, n);
  double *rs = frame.reals("radius", 1, n), *fs = frame.reals("force", 3, n);
  if (comm->nprocs == 1) {
    rank_by_id(local_ids_.data(), n);
    // The frame is written in order (it lives in memory the CFD side reads:
    // scattered stores there would miss the cache on every one); the atoms
    // are read in that order, from this core's cache.
    atom_at_.resize(n);
    long k = 0;
    for (int i = 0; i < nlocal; ++i)
      if (mask[i] & groupbit) atom_at_[place_[k++]] = i;
    for (long q = 0; q < n; ++q) {
      const int i = atom_at_[q];
      ids[q] = atom->tag[i];
      for (int c = 0; c < 3; ++c) {
        xs[3 * q + c] = atom->x[i][c];
        vs[3 * q + c] = atom->v[i][c];
      }
      rs[q] = atom->radius[i];
      drag_->mean_drag(i, fs + 3 * q);
    }
  } else {
    // Rows read in order, written to their places.
    std::vector<int64_t> row_ids(n);
    for (long k = 0; k < n; ++k) row_ids[k] = static_cast<int64_t>(all_rows_[kRow * k]);
    rank_by_id(row_ids.data(), n);
    for (long k = 0; k < n; ++k) {
      const double *r = &all_rows_[kRow * k];
      const long q = place_[k];
      ids[q] = row_ids[k];
      for (int c = 0; c < 3; ++c) {
        xs[3 * q + c] = r[1 + c];
        vs[3 * q + c] = r[4 + c];
        fs[3 * q + c] = r[8 + c];
      }
      rs[q] = r[7];
    }
  }
  drag_->reset_drag_sums();
  out_bytes_ = frame.finish();
  out_frame_ = buffer;
  sent_ids_.assign(ids, ids + n);
}

void FixCoupleSocket::exchange() {
  // Timed in the loop only (the set-up exchange is not part of "Loop time").
  const bool timed = update->setupflag == 0;
  const auto t_pack = std::chrono::steady_clock::now();
  const int64_t step = exchanges_ + 1;
  const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  pack_particles(step, time);
  long n = 0;  // particles with gas from this exchange
  if (comm->me == 0) {
    if (timed) pack_seconds_ += seconds_since(t_pack);
    const auto t_wait = std::chrono::steady_clock::now();
    // Lockstep: the gas the CFD side computes from these particles.
    // Overlapped: the gas of the previous exchange's particles (step 0: the
    // initial gas), while the CFD side computes this one's.
    const int64_t answer = overlapped_ ? step - 1 : step;
    const std::string what = "CFD_TO_DEM of step " + std::to_string(answer);
    try {
      if (overlapped_) {
        channel_->send_built(out_frame_, out_bytes_, &in_, what);
      } else {
        channel_->send_built(out_frame_, out_bytes_, nullptr, what);
        channel_->receive_view(in_, what);
      }
      if (timed) wait_seconds_ += seconds_since(t_wait);
      const auto t_unpack = std::chrono::steady_clock::now();
      // The ids it answers for: those sent with that step (step 0, or the
      // first exchange of a continued run: those sent now).
      const bool for_previous = overlapped_ && answer > 0 && !answer_for_sent_;
      const std::vector<int64_t> &asked = for_previous ? previous_ids_ : sent_ids_;
      answer_for_sent_ = false;
      const uint64_t cells = static_cast<uint64_t>(grid_[0]) * grid_[1];
      const protocol::GasFrame gas = protocol::read_gas(in_, answer, asked, cells);
      n = static_cast<long>(gas.n);
      const double *u = gas.u, *g = gas.gradp, *e = gas.eps_cell;
      eps_field_.assign(gas.eps_field, gas.eps_field + cells);
      if (comm->nprocs == 1) {
        apply_gas(asked.data(), n, u, g, e);
      } else {
        // For every rank: the ids, then u, grad p and eps_cell one block each.
        gas_ids_ = asked;
        gas_values_.resize(7 * n);
        std::copy(u, u + 3 * n, gas_values_.begin());
        std::copy(g, g + 3 * n, gas_values_.begin() + 3 * n);
        std::copy(e, e + n, gas_values_.begin() + 6 * n);
      }
      previous_ids_.swap(sent_ids_);
      if (timed) pack_seconds_ += seconds_since(t_unpack);
    } catch (const protocol::ProtocolError &err) {
      fail(err.what());
    }
  }
  const auto t_scatter = std::chrono::steady_clock::now();
  if (comm->nprocs > 1) {
    // Every rank gets every particle's gas and keeps its own.
    MPI_Bcast(&n, 1, MPI_LONG, 0, world);
    gas_ids_.resize(n);
    gas_values_.resize(7 * n);
    MPI_Bcast(gas_ids_.data(), static_cast<int>(n), MPI_INT64_T, 0, world);
    MPI_Bcast(gas_values_.data(), static_cast<int>(7 * n), MPI_DOUBLE, 0, world);
    const double *v = gas_values_.data();
    apply_gas(gas_ids_.data(), n, v, v + 3 * n, v + 6 * n);
  }
  drag_->mark_gas_updated();
  if (comm->me == 0 && timed) pack_seconds_ += seconds_since(t_scatter);
  ++exchanges_;
  last_exchange_step_ = update->ntimestep;
}

void FixCoupleSocket::apply_gas(const int64_t *ids, long n, const double *u, const double *gradp,
                                const double *eps_cell) {
  const int nlocal = atom->nlocal;
  for (long k = 0; k < n; ++k) {
    const int i = atom->map(static_cast<int>(ids[k]));
    // Another rank owns it, or (overlapped) it left since it was sent.
    if (i < 0 || i >= nlocal) continue;
    drag_->set_particle_gas(i, &u[3 * k], &gradp[3 * k], eps_cell[k]);
  }
}

double FixCoupleSocket::compute_vector(int i) {
  if (i == 0) return static_cast<double>(exchanges_);
  return i == 1 ? wait_seconds_ : pack_seconds_;
}

}  // namespace liggfoam
