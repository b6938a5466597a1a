#include "fix_couple_socket.h"

#include <mpi.h>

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
    } else if (key == "capacity") {
      need(1);
      capacity_ = static_cast<long>(force->numeric(FLERR, arg[iarg + 1]));
      if (capacity_ < 1) bad("capacity must be >= 1");
      iarg += 2;
    } else {
      bad("unknown keyword '" + key + "' (known: drag, grid, interval, timeout, capacity)");
    }
  }
  if (drag_id_.empty()) bad("needs 'drag ID' of the fix pcdd/drag to fill");
  if (grid_[0] == 0) bad("needs 'grid NX NY' of the CFD grid (checked against the CFD side)");
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;
  nevery = 1;
}

FixCoupleSocket::~FixCoupleSocket() {
  // The run is over: tell the CFD side and wait for its END (it writes its
  // final state first).
  if (channel_) {
    try {
      protocol::Frame end;
      end.kind = protocol::Kind::end;
      end.step = exchanges_;
      channel_->send(end);
      const protocol::Frame reply = channel_->receive("END after the last exchange");
      if (reply.kind != protocol::Kind::end && screen)
        std::fprintf(screen, "fix couple/socket: the CFD side answered END with %s\n", protocol::kind_name(reply.kind));
    } catch (const protocol::ProtocolError &e) {
      if (screen) std::fprintf(screen, "fix couple/socket: at the end of the run: %s\n", e.what());
    }
  }
}

int FixCoupleSocket::setmask() { return END_OF_STEP; }

void FixCoupleSocket::fail(const std::string &message) {
  // Root only: tell the peer, then stop every rank.
  const std::string text = "fix couple/socket, step " + std::to_string(update->ntimestep) + ": " + message;
  if (channel_) channel_->send_error(exchanges_ + 1, text);
  channel_.reset();
  error->one(FLERR, text.c_str());
  std::abort();  // error->one does not return
}

void FixCoupleSocket::init() {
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
  int ok = 1;
  std::string problem;
  if (comm->me == 0) {
    try {
      channel_ = std::make_unique<protocol::Channel>(protocol::Channel::connect(address_, "CFD side", timeout_));
      channel_->send(mine.frame());
      const protocol::Hello theirs = protocol::Hello::from(channel_->receive("the CFD side's HELLO"));
      problem = protocol::mismatch(mine, theirs);
    } catch (const protocol::ProtocolError &e) {
      problem = e.what();
    }
    if (!problem.empty()) ok = 0;
    if (!ok) fail("handshake refused: " + problem);
    if (screen) std::fprintf(screen, "fix couple/socket: connected to the CFD side at %s\n", address_.c_str());
    if (logfile) std::fprintf(logfile, "fix couple/socket: connected to the CFD side at %s\n", address_.c_str());
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
}

void FixCoupleSocket::setup(int /*vflag*/) {
  if (exchanges_ == 0 && !channel_ && last_exchange_step_ < 0) handshake();
  if (update->ntimestep % interval_ == 0 && last_exchange_step_ != update->ntimestep) exchange();
}

void FixCoupleSocket::end_of_step() {
  // Exchange at every multiple of the interval except the run's last step:
  // the gas is then advanced exactly to the end of the DEM run.
  if (update->ntimestep % interval_ == 0 && update->ntimestep != update->laststep) exchange();
}

void FixCoupleSocket::exchange() {
  const auto t_pack = std::chrono::steady_clock::now();
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  // Local rows: id, x y z, vx vy vz, radius, fx fy fz (11 doubles).
  std::vector<double> local;
  local.reserve(11 * static_cast<size_t>(nlocal));
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit)) continue;
    double drag[3];
    drag_->mean_drag(i, drag);
    local.insert(local.end(), {static_cast<double>(atom->tag[i]), atom->x[i][0], atom->x[i][1], atom->x[i][2],
                               atom->v[i][0], atom->v[i][1], atom->v[i][2], atom->radius[i], drag[0], drag[1],
                               drag[2]});
  }
  drag_->reset_drag_sums();
  const std::vector<double> all = gather_on_root(local, world);

  const int64_t step = exchanges_ + 1;
  const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  // Root: sort by id, send, receive; then everyone gets id and gas per particle.
  long n = 0;
  std::vector<double> gas;  // per particle: id, ux uy uz, gx gy gz, eps_cell (8)
  if (comm->me == 0) {
    n = static_cast<long>(all.size() / 11);
    if (n > capacity_) fail("the group holds " + std::to_string(n) + " particles, above the capacity " +
                            std::to_string(capacity_) + " announced to the CFD side");
    // Sort (id, row) pairs: contiguous keys sort faster than rows looked up
    // through an index.
    std::vector<std::pair<double, long>> keyed(n);
    for (long k = 0; k < n; ++k) keyed[k] = {all[11 * k], k};
    std::sort(keyed.begin(), keyed.end());
    protocol::Frame out;
    out.kind = protocol::Kind::dem_to_cfd;
    out.step = step;
    out.time = time;
    out.count = n;
    std::vector<int64_t> ids(n);
    std::vector<double> xs(3 * n), vs(3 * n), rs(n), fs(3 * n);
    for (long k = 0; k < n; ++k) {
      const double *r = &all[11 * keyed[k].second];
      ids[k] = static_cast<int64_t>(r[0]);
      for (int c = 0; c < 3; ++c) {
        xs[3 * k + c] = r[1 + c];
        vs[3 * k + c] = r[4 + c];
        fs[3 * k + c] = r[8 + c];
      }
      rs[k] = r[7];
    }
    out.fields = {protocol::Field::ints("id", ids), protocol::Field::reals("x", std::move(xs), 3),
                  protocol::Field::reals("v", std::move(vs), 3), protocol::Field::reals("radius", std::move(rs)),
                  protocol::Field::reals("force", std::move(fs), 3)};
    pack_seconds_ += seconds_since(t_pack);
    const auto t_wait = std::chrono::steady_clock::now();
    protocol::Frame in;
    try {
      channel_->send(out);
      in = channel_->receive("CFD_TO_DEM of step " + std::to_string(step));
      protocol::expect(in, protocol::Kind::cfd_to_dem, step, "CFD side");
      if (in.count != n) throw protocol::ProtocolError("the CFD side answered for " + std::to_string(in.count) +
                                                       " particles, " + std::to_string(n) + " were sent");
      const auto &rid = in.require("id", protocol::Type::i64, 1, n).i64;
      if (rid != ids) throw protocol::ProtocolError("the CFD side's ids differ from those sent");
      const auto &u = in.require("u", protocol::Type::f64, 3, n).f64;
      const auto &g = in.require("gradp", protocol::Type::f64, 3, n).f64;
      const auto &e = in.require("eps_cell", protocol::Type::f64, 1, n).f64;
      eps_field_ = in.require("eps_field", protocol::Type::f64, 1, static_cast<uint64_t>(grid_[0]) * grid_[1]).f64;
      gas.resize(8 * n);
      for (long k = 0; k < n; ++k) {
        gas[8 * k] = static_cast<double>(ids[k]);
        for (int c = 0; c < 3; ++c) {
          gas[8 * k + 1 + c] = u[3 * k + c];
          gas[8 * k + 4 + c] = g[3 * k + c];
        }
        gas[8 * k + 7] = e[k];
      }
    } catch (const protocol::ProtocolError &err) {
      fail(err.what());
    }
    wait_seconds_ += seconds_since(t_wait);
  }
  const auto t_scatter = std::chrono::steady_clock::now();
  MPI_Bcast(&n, 1, MPI_LONG, 0, world);
  gas.resize(8 * n);
  MPI_Bcast(gas.data(), static_cast<int>(8 * n), MPI_DOUBLE, 0, world);
  for (long k = 0; k < n; ++k) {
    const int i = atom->map(static_cast<int>(gas[8 * k]));
    if (i < 0 || i >= nlocal) continue;  // another rank owns it
    drag_->set_particle_gas(i, &gas[8 * k + 1], &gas[8 * k + 4], gas[8 * k + 7]);
  }
  drag_->mark_gas_updated();
  if (comm->me == 0) pack_seconds_ += seconds_since(t_scatter);
  ++exchanges_;
  last_exchange_step_ = update->ntimestep;
}

double FixCoupleSocket::compute_vector(int i) {
  if (i == 0) return static_cast<double>(exchanges_);
  return i == 1 ? wait_seconds_ : pack_seconds_;
}

}  // namespace liggfoam
