// The liggfoam wire protocol, version 1 (coupling/PROTOCOL.md): frames of
// named, typed arrays over a Unix-domain or TCP stream socket, with a
// timeout on every wait. Header-only, used by fix couple/socket (LIGGGHTS)
// and by pcddFoam's coupled mode. Errors are ProtocolError exceptions with
// a message that names the peer and what went wrong.
#ifndef LIGGFOAM_PROTOCOL_H
#define LIGGFOAM_PROTOCOL_H

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace liggfoam {
namespace protocol {

constexpr uint16_t kVersion = 1;
constexpr char kMagic[4] = {'L', 'G', 'F', 'M'};
constexpr size_t kHeaderSize = 48;
constexpr uint64_t kMaxPayload = uint64_t(1) << 30;

enum class Kind : uint16_t { hello = 1, dem_to_cfd = 2, cfd_to_dem = 3, end = 4, error = 5 };
enum class Type : uint8_t { f64 = 1, i64 = 2, text = 3 };

inline const char *kind_name(Kind k) {
  switch (k) {
    case Kind::hello: return "HELLO";
    case Kind::dem_to_cfd: return "DEM_TO_CFD";
    case Kind::cfd_to_dem: return "CFD_TO_DEM";
    case Kind::end: return "END";
    case Kind::error: return "ERROR";
  }
  return "?";
}

struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Field {
  std::string name;
  Type type = Type::f64;
  uint32_t ncomp = 1;
  std::vector<double> f64;
  std::vector<int64_t> i64;
  std::string text;

  uint64_t nelem() const {
    if (type == Type::text) return text.size();
    const size_t n = type == Type::f64 ? f64.size() : i64.size();
    return ncomp ? n / ncomp : 0;
  }
  static Field reals(std::string n, std::vector<double> v, uint32_t comp = 1) {
    Field f; f.name = std::move(n); f.type = Type::f64; f.ncomp = comp; f.f64 = std::move(v); return f;
  }
  static Field ints(std::string n, std::vector<int64_t> v, uint32_t comp = 1) {
    Field f; f.name = std::move(n); f.type = Type::i64; f.ncomp = comp; f.i64 = std::move(v); return f;
  }
  static Field string(std::string n, std::string v) {
    Field f; f.name = std::move(n); f.type = Type::text; f.ncomp = 1; f.text = std::move(v); return f;
  }
};

struct Frame {
  Kind kind = Kind::hello;
  int64_t step = 0;
  double time = 0.0;
  int64_t count = 0;
  std::vector<Field> fields;

  const Field *find(const std::string &name) const {
    for (const auto &f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
  // A field that must be there with this type, components and element count.
  const Field &require(const std::string &name, Type type, uint32_t ncomp, uint64_t nelem) const {
    const Field *f = find(name);
    if (!f) throw ProtocolError(std::string(kind_name(kind)) + " frame lacks field '" + name + "'");
    if (f->type != type || f->ncomp != ncomp || f->nelem() != nelem)
      throw ProtocolError(std::string(kind_name(kind)) + " field '" + name + "' has type " +
                          std::to_string(int(f->type)) + " x " + std::to_string(f->ncomp) + ", " +
                          std::to_string(f->nelem()) + " elements; expected type " +
                          std::to_string(int(type)) + " x " + std::to_string(ncomp) + ", " +
                          std::to_string(nelem));
    return *f;
  }
};

// --- encoding (little-endian; this code assumes a little-endian host) -----

namespace detail {
inline void put(std::vector<uint8_t> &out, const void *p, size_t n) {
  const auto *b = static_cast<const uint8_t *>(p);
  out.insert(out.end(), b, b + n);
}
template <typename T> void put(std::vector<uint8_t> &out, T v) { put(out, &v, sizeof v); }
inline void pad8(std::vector<uint8_t> &out) { while (out.size() % 8) out.push_back(0); }
template <typename T> T get(const uint8_t *p) { T v; std::memcpy(&v, p, sizeof v); return v; }
inline size_t padded(size_t n) { return (n + 7) / 8 * 8; }
}  // namespace detail

inline std::vector<uint8_t> encode(const Frame &frame) {
  using namespace detail;
  // One buffer, sized up front: header, then each field's head, name and data.
  size_t size = 0;
  for (const auto &f : frame.fields)
    size += 16 + padded(f.name.size()) +
            padded(f.type == Type::text ? f.text.size() : 8 * (f.type == Type::f64 ? f.f64.size() : f.i64.size()));
  std::vector<uint8_t> payload;
  payload.reserve(size);
  for (const auto &f : frame.fields) {
    if (f.name.empty() || f.name.size() > 64) throw ProtocolError("field name '" + f.name + "' must be 1-64 bytes");
    put<uint16_t>(payload, static_cast<uint16_t>(f.name.size()));
    put<uint8_t>(payload, static_cast<uint8_t>(f.type));
    put<uint8_t>(payload, 0);
    put<uint32_t>(payload, f.ncomp);
    put<uint64_t>(payload, f.nelem());
    put(payload, f.name.data(), f.name.size());
    pad8(payload);
    if (f.type == Type::f64) put(payload, f.f64.data(), f.f64.size() * 8);
    else if (f.type == Type::i64) put(payload, f.i64.data(), f.i64.size() * 8);
    else put(payload, f.text.data(), f.text.size());
    pad8(payload);
  }
  std::vector<uint8_t> out;
  out.reserve(kHeaderSize + payload.size());
  put(out, kMagic, 4);
  put<uint16_t>(out, kVersion);
  put<uint16_t>(out, static_cast<uint16_t>(frame.kind));
  put<int64_t>(out, frame.step);
  put<double>(out, frame.time);
  put<int64_t>(out, frame.count);
  put<uint32_t>(out, static_cast<uint32_t>(frame.fields.size()));
  put<uint32_t>(out, 0);
  put<uint64_t>(out, payload.size());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

// Header check; returns the payload size.
inline uint64_t decode_header(const uint8_t *h, Frame &frame, uint32_t &nfields) {
  using namespace detail;
  if (std::memcmp(h, kMagic, 4) != 0) throw ProtocolError("not a liggfoam frame (bad magic)");
  const uint16_t version = get<uint16_t>(h + 4);
  if (version != kVersion)
    throw ProtocolError("protocol version " + std::to_string(version) + " (or another byte order); this side speaks " +
                        std::to_string(kVersion));
  const uint16_t kind = get<uint16_t>(h + 6);
  if (kind < 1 || kind > 5) throw ProtocolError("unknown frame kind " + std::to_string(kind));
  frame.kind = static_cast<Kind>(kind);
  frame.step = get<int64_t>(h + 8);
  frame.time = get<double>(h + 16);
  frame.count = get<int64_t>(h + 24);
  nfields = get<uint32_t>(h + 32);
  const uint64_t size = get<uint64_t>(h + 40);
  if (size > kMaxPayload) throw ProtocolError("payload of " + std::to_string(size) + " bytes is above the 1 GiB limit");
  if (frame.count < 0) throw ProtocolError("negative particle count");
  return size;
}

inline void decode_payload(const uint8_t *p, uint64_t size, uint32_t nfields, Frame &frame) {
  using namespace detail;
  uint64_t at = 0;
  auto need = [&](uint64_t n, const char *what) {
    if (n > size - at) throw ProtocolError(std::string("frame ends inside ") + what);
  };
  frame.fields.clear();
  for (uint32_t k = 0; k < nfields; ++k) {
    need(16, "a field header");
    Field f;
    const uint16_t name_len = get<uint16_t>(p + at);
    const uint8_t type = get<uint8_t>(p + at + 2);
    f.ncomp = get<uint32_t>(p + at + 4);
    const uint64_t nelem = get<uint64_t>(p + at + 8);
    at += 16;
    if (name_len == 0 || name_len > 64) throw ProtocolError("field name length " + std::to_string(name_len));
    if (type < 1 || type > 3) throw ProtocolError("unknown field type " + std::to_string(type));
    f.type = static_cast<Type>(type);
    if (f.ncomp == 0 || f.ncomp > 16) throw ProtocolError("field with " + std::to_string(f.ncomp) + " components");
    need(padded(name_len), "a field name");
    f.name.assign(reinterpret_cast<const char *>(p + at), name_len);
    at += padded(name_len);
    if (nelem > kMaxPayload) throw ProtocolError("field '" + f.name + "' is too large");
    const uint64_t bytes = f.type == Type::text ? nelem : nelem * f.ncomp * 8;
    need(padded(bytes), "field data");
    if (f.type == Type::f64) {
      f.f64.resize(nelem * f.ncomp);
      std::memcpy(f.f64.data(), p + at, bytes);
    } else if (f.type == Type::i64) {
      f.i64.resize(nelem * f.ncomp);
      std::memcpy(f.i64.data(), p + at, bytes);
    } else {
      f.text.assign(reinterpret_cast<const char *>(p + at), bytes);
    }
    at += padded(bytes);
    frame.fields.push_back(std::move(f));
  }
  if (at != size) throw ProtocolError("payload size " + std::to_string(size) + " does not match its fields (" +
                                      std::to_string(at) + " bytes)");
}

inline Frame decode(const std::vector<uint8_t> &bytes) {
  if (bytes.size() < kHeaderSize) throw ProtocolError("frame shorter than its header");
  Frame frame;
  uint32_t nfields = 0;
  const uint64_t size = decode_header(bytes.data(), frame, nfields);
  if (bytes.size() - kHeaderSize != size) throw ProtocolError("frame length does not match its payload size");
  decode_payload(bytes.data() + kHeaderSize, size, nfields, frame);
  return frame;
}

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

  Frame frame() const {
    Frame f;
    f.kind = Kind::hello;
    f.fields = {Field::string("side", side), Field::string("units", units), Field::reals("dem_dt", {dem_dt}),
                Field::reals("cfd_dt", {cfd_dt}), Field::ints("interval", {interval}),
                Field::reals("domain", std::vector<double>(domain, domain + 6)),
                Field::ints("grid", {grid[0], grid[1]}), Field::ints("capacity", {capacity}),
                Field::string("sends", sends)};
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
    return h;
  }
};

constexpr const char *kDemSends = "id,x,v,radius,force";
constexpr const char *kCfdSends = "id,u,gradp,eps_cell,eps_field";

inline std::string num(double v) { char b[32]; std::snprintf(b, sizeof b, "%.17g", v); return b; }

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
  const std::string want_sends = theirs.side == "dem" ? kDemSends : kCfdSends;
  if (theirs.sends != want_sends) return "peer sends '" + theirs.sends + "', expected '" + want_sends + "'";
  return "";
}

// --- transport -------------------------------------------------------------

struct Address {
  bool tcp = false;
  std::string path;  // unix
  std::string host;  // tcp
  int port = 0;

  static Address parse(const std::string &text) {
    Address a;
    if (text.rfind("unix:", 0) == 0) {
      a.path = text.substr(5);
      if (a.path.empty() || a.path.size() >= sizeof(sockaddr_un::sun_path))
        throw ProtocolError("unix socket path '" + a.path + "' is empty or too long");
    } else if (text.rfind("tcp:", 0) == 0) {
      const std::string rest = text.substr(4);
      const auto colon = rest.rfind(':');
      if (colon == std::string::npos) throw ProtocolError("tcp address '" + text + "' needs tcp:HOST:PORT");
      a.tcp = true;
      a.host = rest.substr(0, colon);
      if (a.host.empty()) a.host = "127.0.0.1";
      try { a.port = std::stoi(rest.substr(colon + 1)); } catch (...) { a.port = -1; }
      if (a.port <= 0 || a.port > 65535) throw ProtocolError("tcp port in '" + text + "' must be 1-65535");
    } else {
      throw ProtocolError("address '" + text + "' must start with unix: or tcp:");
    }
    return a;
  }
};

class Channel {
 public:
  Channel(int fd, std::string peer, double timeout) : fd_(fd), peer_(std::move(peer)), timeout_(timeout) {}
  Channel(const Channel &) = delete;
  Channel &operator=(const Channel &) = delete;
  Channel(Channel &&o) noexcept : fd_(o.fd_), peer_(std::move(o.peer_)), timeout_(o.timeout_) { o.fd_ = -1; }
  ~Channel() { close(); }

  // Listen on `address`, accept one peer within `timeout` seconds.
  static Channel accept(const std::string &address, const std::string &peer, double timeout) {
    const Address a = Address::parse(address);
    int server = -1;
    if (a.tcp) {
      server = ::socket(AF_INET, SOCK_STREAM, 0);
      int yes = 1;
      ::setsockopt(server, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
      sockaddr_in sa{};
      sa.sin_family = AF_INET;
      sa.sin_port = htons(static_cast<uint16_t>(a.port));
      if (::inet_pton(AF_INET, a.host.c_str(), &sa.sin_addr) != 1)
        throw ProtocolError("tcp host '" + a.host + "' is not an IPv4 address");
      if (::bind(server, reinterpret_cast<sockaddr *>(&sa), sizeof sa) != 0)
        throw ProtocolError("cannot bind " + address + ": " + std::strerror(errno));
    } else {
      server = ::socket(AF_UNIX, SOCK_STREAM, 0);
      sockaddr_un su{};
      su.sun_family = AF_UNIX;
      std::strncpy(su.sun_path, a.path.c_str(), sizeof su.sun_path - 1);
      ::unlink(a.path.c_str());
      if (::bind(server, reinterpret_cast<sockaddr *>(&su), sizeof su) != 0)
        throw ProtocolError("cannot bind " + address + ": " + std::strerror(errno));
    }
    if (::listen(server, 1) != 0) throw ProtocolError("cannot listen on " + address + ": " + std::strerror(errno));
    pollfd pfd{server, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(timeout * 1000));
    if (ready <= 0) {
      ::close(server);
      if (!a.tcp) ::unlink(a.path.c_str());
      throw ProtocolError("no " + peer + " connected to " + address + " within " + num(timeout) + " s");
    }
    const int fd = ::accept(server, nullptr, nullptr);
    ::close(server);
    if (!a.tcp) ::unlink(a.path.c_str());
    if (fd < 0) throw ProtocolError("accept on " + address + " failed: " + std::strerror(errno));
    return Channel(fd, peer, timeout);
  }

  // Connect to `address`, retrying until `timeout` seconds have passed.
  static Channel connect(const std::string &address, const std::string &peer, double timeout) {
    const Address a = Address::parse(address);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (true) {
      int fd = -1, rc = -1;
      if (a.tcp) {
        fd = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in sa{};
        sa.sin_family = AF_INET;
        sa.sin_port = htons(static_cast<uint16_t>(a.port));
        ::inet_pton(AF_INET, a.host.c_str(), &sa.sin_addr);
        rc = ::connect(fd, reinterpret_cast<sockaddr *>(&sa), sizeof sa);
        int yes = 1;
        if (rc == 0) ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
      } else {
        fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
        sockaddr_un su{};
        su.sun_family = AF_UNIX;
        std::strncpy(su.sun_path, a.path.c_str(), sizeof su.sun_path - 1);
        rc = ::connect(fd, reinterpret_cast<sockaddr *>(&su), sizeof su);
      }
      if (rc == 0) return Channel(fd, peer, timeout);
      ::close(fd);
      if (std::chrono::steady_clock::now() > deadline)
        throw ProtocolError("cannot connect to the " + peer + " at " + address + " within " + num(timeout) + " s");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  void send(const Frame &frame) {
    const std::vector<uint8_t> bytes = encode(frame);
    size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw ProtocolError("sending " + std::string(kind_name(frame.kind)) + " to the " + peer_ + " failed: " +
                            std::strerror(errno));
      }
      sent += static_cast<size_t>(n);
    }
  }

  Frame receive(const std::string &waiting_for) {
    uint8_t header[kHeaderSize];
    read_exactly(header, kHeaderSize, waiting_for);
    Frame frame;
    uint32_t nfields = 0;
    uint64_t size = 0;
    try {
      size = decode_header(header, frame, nfields);
    } catch (const ProtocolError &e) {
      throw ProtocolError("malformed frame from the " + peer_ + " (" + waiting_for + "): " + e.what());
    }
    std::vector<uint8_t> payload(size);
    read_exactly(payload.data(), size, waiting_for);
    try {
      decode_payload(payload.data(), size, nfields, frame);
    } catch (const ProtocolError &e) {
      throw ProtocolError("malformed frame from the " + peer_ + " (" + waiting_for + "): " + e.what());
    }
    if (frame.kind == Kind::error) {
      const Field *m = frame.find("message");
      throw ProtocolError("the " + peer_ + " reported at step " + std::to_string(frame.step) + ": " +
                          (m ? m->text : std::string("(no message)")));
    }
    return frame;
  }

  // Best effort: tell the peer why this side stops.
  void send_error(int64_t step, const std::string &message) noexcept {
    try {
      Frame f;
      f.kind = Kind::error;
      f.step = step;
      f.fields = {Field::string("message", message)};
      send(f);
    } catch (...) {
    }
  }

  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  const std::string &peer() const { return peer_; }

 private:
  int fd_;
  std::string peer_;
  double timeout_;

  void read_exactly(uint8_t *buf, size_t n, const std::string &waiting_for) {
    size_t got = 0;
    while (got < n) {
      pollfd pfd{fd_, POLLIN, 0};
      const int ready = ::poll(&pfd, 1, static_cast<int>(timeout_ * 1000));
      if (ready == 0)
        throw ProtocolError("the " + peer_ + " sent nothing for " + num(timeout_) + " s while waiting for " + waiting_for);
      if (ready < 0) {
        if (errno == EINTR) continue;
        throw ProtocolError("poll failed: " + std::string(std::strerror(errno)));
      }
      const ssize_t r = ::recv(fd_, buf + got, n - got, 0);
      if (r == 0) throw ProtocolError("the " + peer_ + " closed the connection while this side waited for " + waiting_for);
      if (r < 0) {
        if (errno == EINTR) continue;
        throw ProtocolError("receiving from the " + peer_ + " failed: " + std::strerror(errno));
      }
      got += static_cast<size_t>(r);
    }
  }
};

// Check the step and kind of a received exchange frame.
inline void expect(const Frame &f, Kind kind, int64_t step, const std::string &peer) {
  if (f.kind != kind)
    throw ProtocolError("expected " + std::string(kind_name(kind)) + " for step " + std::to_string(step) +
                        " from the " + peer + ", got " + kind_name(f.kind));
  if (f.step != step)
    throw ProtocolError("the " + peer + " sent step " + std::to_string(f.step) + ", expected step " +
                        std::to_string(step));
}

}  // namespace protocol
}  // namespace liggfoam

#endif
