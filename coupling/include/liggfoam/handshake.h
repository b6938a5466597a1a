// The handshake of the liggfoam wire protocol (coupling/PROTOCOL.md): the
// HELLO each side sends and the check of the peer's against its own.
#ifndef LIGGFOAM_HANDSHAKE_H
#define LIGGFOAM_HANDSHAKE_H

#include <cmath>
#include <cstdio>
#include <string>

#include "liggfoam/frame.h"

namespace liggfoam {
namespace protocol {

// --- handshake -------------------------------------------------------------

struct Hello {
  std::string side;  // "dem" or "cfd"
  std::string units = "SI";
  double dem_dt = 0, cfd_dt = 0;
  int64_t interval = 0;
  double domain[6] = {0, 0, 0, 0, 0, 0};
  int64_t grid[2] = {0, 0};
  int64_t capacity = 0;
  std::string sends;
  std::string schedule = "lockstep";  // or "overlapped" (PROTOCOL.md, Schedules)
  std::string transport = "stream";   // or "shm": this side can share memory (PROTOCOL.md)

  Frame frame() const {
    Frame f;
    f.kind = Kind::hello;
    f.fields = {Field::string("side", side), Field::string("units", units), Field::reals("dem_dt", {dem_dt}),
                Field::reals("cfd_dt", {cfd_dt}), Field::ints("interval", {interval}),
                Field::reals("domain", std::vector<double>(domain, domain + 6)),
                Field::ints("grid", {grid[0], grid[1]}), Field::ints("capacity", {capacity}),
                Field::string("sends", sends), Field::string("schedule", schedule),
                Field::string("transport", transport)};
    return f;
  }

  static Hello from(const Frame &f) {
    if (f.kind != Kind::hello) throw ProtocolError(std::string("expected HELLO, got ") + kind_name(f.kind));
    Hello h;
    h.side = f.require("side", Type::text, 1, f.find("side") ? f.find("side")->nelem() : 0).text;
    h.units = f.require("units", Type::text, 1, f.find("units") ? f.find("units")->nelem() : 0).text;
    h.dem_dt = f.require("dem_dt", Type::f64, 1, 1).f64[0];
    h.cfd_dt = f.require("cfd_dt", Type::f64, 1, 1).f64[0];
    h.interval = f.require("interval", Type::i64, 1, 1).i64[0];
    const auto &d = f.require("domain", Type::f64, 1, 6).f64;
    std::copy(d.begin(), d.end(), h.domain);
    const auto &g = f.require("grid", Type::i64, 1, 2).i64;
    h.grid[0] = g[0];
    h.grid[1] = g[1];
    h.capacity = f.require("capacity", Type::i64, 1, 1).i64[0];
    h.sends = f.require("sends", Type::text, 1, f.find("sends") ? f.find("sends")->nelem() : 0).text;
    h.schedule = f.require("schedule", Type::text, 1, f.find("schedule") ? f.find("schedule")->nelem() : 0).text;
    h.transport = f.require("transport", Type::text, 1, f.find("transport") ? f.find("transport")->nelem() : 0).text;
    return h;
  }
};

constexpr const char *kDemSends = "id,x,v,radius,force";
constexpr const char *kCfdSends = "id,u,gradp,eps_cell,eps_field";

inline std::string num(double v) { char b[32]; std::snprintf(b, sizeof b, "%.17g", v); return b; }

// Shared memory is used when both sides offer it (a Unix socket, two C++
// ends); otherwise frames go through the socket. Not a mismatch either way.
inline bool both_share(const Hello &mine, const Hello &theirs) {
  return mine.transport == "shm" && theirs.transport == "shm";
}

// Empty if `mine` and `theirs` agree, else what differs (for an ERROR frame).
inline std::string mismatch(const Hello &mine, const Hello &theirs) {
  auto close = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(std::fabs(a), std::fabs(b)); };
  const std::string want_side = mine.side == "dem" ? "cfd" : "dem";
  if (theirs.side != want_side) return "peer side '" + theirs.side + "', expected '" + want_side + "'";
  if (theirs.units != mine.units) return "units '" + theirs.units + "' vs '" + mine.units + "'";
  if (!close(theirs.dem_dt, mine.dem_dt))
    return "DEM step " + num(theirs.dem_dt) + " s vs " + num(mine.dem_dt) + " s";
  if (!close(theirs.cfd_dt, mine.cfd_dt))
    return "CFD step " + num(theirs.cfd_dt) + " s vs " + num(mine.cfd_dt) + " s";
  const double ratio = mine.cfd_dt / mine.dem_dt;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio || static_cast<int64_t>(std::round(ratio)) != mine.interval)
    return "exchange interval " + std::to_string(mine.interval) + " is not CFD step / DEM step = " + num(ratio);
  if (theirs.interval != mine.interval)
    return "exchange interval " + std::to_string(theirs.interval) + " vs " + std::to_string(mine.interval);
  if (theirs.schedule != mine.schedule)
    return "coupling schedule '" + theirs.schedule + "' vs '" + mine.schedule + "'";
  for (int k = 0; k < 6; ++k)
    if (!close(theirs.domain[k], mine.domain[k]))
      return "domain bound " + std::to_string(k) + ": " + num(theirs.domain[k]) + " vs " + num(mine.domain[k]);
  if (theirs.grid[0] != mine.grid[0] || theirs.grid[1] != mine.grid[1])
    return "grid " + std::to_string(theirs.grid[0]) + " x " + std::to_string(theirs.grid[1]) + " vs " +
           std::to_string(mine.grid[0]) + " x " + std::to_string(mine.grid[1]);
  const int64_t dem_cap = mine.side == "dem" ? mine.capacity : theirs.capacity;
  const int64_t cfd_cap = mine.side == "dem" ? theirs.capacity : mine.capacity;
  if (dem_cap > cfd_cap)
    return "DEM capacity " + std::to_string(dem_cap) + " particles above the CFD's " + std::to_string(cfd_cap);
  if (theirs.transport != "stream" && theirs.transport != "shm")
    return "transport '" + theirs.transport + "', expected 'stream' or 'shm'";
  const std::string want_sends = theirs.side == "dem" ? kDemSends : kCfdSends;
  if (theirs.sends != want_sends) return "peer sends '" + theirs.sends + "', expected '" + want_sends + "'";
  return "";
}

}  // namespace protocol
}  // namespace liggfoam

#endif
