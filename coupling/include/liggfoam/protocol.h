// The liggfoam wire protocol, version 2 (coupling/PROTOCOL.md): frames of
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
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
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

constexpr uint16_t kVersion = 2;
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

// The bytes of a frame as segments for one gathered write: the header and
// the field heads are built here, the field data is referenced where it lies
// (a frame of 8000 particles is ~0.7 MB; copying it first would double the
// memory traffic of the send). The frame must outlive its FrameBytes.
class FrameBytes {
 public:
  explicit FrameBytes(const Frame &frame) {
    using namespace detail;
    size_t heads = kHeaderSize, payload = 0;
    for (const auto &f : frame.fields) {
      if (f.name.empty() || f.name.size() > 64) throw ProtocolError("field name '" + f.name + "' must be 1-64 bytes");
      heads += 16 + padded(f.name.size());
      payload += 16 + padded(f.name.size()) + padded(data_bytes(f));
    }
    heads_.reserve(heads);  // segments point into it: no reallocation below
    put(heads_, kMagic, 4);
    put<uint16_t>(heads_, kVersion);
    put<uint16_t>(heads_, static_cast<uint16_t>(frame.kind));
    put<int64_t>(heads_, frame.step);
    put<double>(heads_, frame.time);
    put<int64_t>(heads_, frame.count);
    put<uint32_t>(heads_, static_cast<uint32_t>(frame.fields.size()));
    put<uint32_t>(heads_, 0);
    put<uint64_t>(heads_, payload);
    size_t head_start = 0;
    for (const auto &f : frame.fields) {
      put<uint16_t>(heads_, static_cast<uint16_t>(f.name.size()));
      put<uint8_t>(heads_, static_cast<uint8_t>(f.type));
      put<uint8_t>(heads_, 0);
      put<uint32_t>(heads_, f.ncomp);
      put<uint64_t>(heads_, f.nelem());
      put(heads_, f.name.data(), f.name.size());
      pad8(heads_);
      add(heads_.data() + head_start, heads_.size() - head_start);
      head_start = heads_.size();
      const void *data = f.type == Type::f64 ? static_cast<const void *>(f.f64.data())
                         : f.type == Type::i64 ? static_cast<const void *>(f.i64.data())
                                               : static_cast<const void *>(f.text.data());
      add(data, data_bytes(f));
      add(kZeros, padded(data_bytes(f)) - data_bytes(f));
    }
    if (frame.fields.empty()) add(heads_.data(), heads_.size());
  }
  const std::vector<iovec> &segments() const { return segments_; }
  size_t size() const { return size_; }
  std::vector<uint8_t> concatenated() const {
    std::vector<uint8_t> out;
    out.reserve(size_);
    for (const auto &s : segments_) detail::put(out, s.iov_base, s.iov_len);
    return out;
  }

 private:
  static constexpr uint8_t kZeros[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<uint8_t> heads_;
  std::vector<iovec> segments_;
  size_t size_ = 0;

  static size_t data_bytes(const Field &f) {
    return f.type == Type::text ? f.text.size() : 8 * (f.type == Type::f64 ? f.f64.size() : f.i64.size());
  }
  void add(const void *p, size_t n) {
    if (n == 0) return;
    segments_.push_back(iovec{const_cast<void *>(p), n});
    size_ += n;
  }
};

inline std::vector<uint8_t> encode(const Frame &frame) { return FrameBytes(frame).concatenated(); }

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

// Fields into `frame`, reusing the storage of the fields it already holds
// (a receiver that keeps its frame between exchanges allocates nothing).
inline void decode_payload(const uint8_t *p, uint64_t size, uint32_t nfields, Frame &frame) {
  using namespace detail;
  uint64_t at = 0;
  auto need = [&](uint64_t n, const char *what) {
    if (n > size - at) throw ProtocolError(std::string("frame ends inside ") + what);
  };
  if (nfields > size / 16) throw ProtocolError("frame announces " + std::to_string(nfields) + " fields in " +
                                               std::to_string(size) + " bytes");
  frame.fields.resize(nfields);
  for (uint32_t k = 0; k < nfields; ++k) {
    need(16, "a field header");
    Field &f = frame.fields[k];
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
    f.f64.clear();
    f.i64.clear();
    f.text.clear();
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
  std::string schedule = "lockstep";  // or "overlapped" (PROTOCOL.md, Schedules)

  Frame frame() const {
    Frame f;
    f.kind = Kind::hello;
    f.fields = {Field::string("side", side), Field::string("units", units), Field::reals("dem_dt", {dem_dt}),
                Field::reals("cfd_dt", {cfd_dt}), Field::ints("interval", {interval}),
                Field::reals("domain", std::vector<double>(domain, domain + 6)),
                Field::ints("grid", {grid[0], grid[1]}), Field::ints("capacity", {capacity}),
                Field::string("sends", sends), Field::string("schedule", schedule)};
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
  Channel(int fd, std::string peer, double timeout) : fd_(fd), peer_(std::move(peer)), timeout_(timeout) {
    size_buffers(fd_);
  }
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

  // Send one frame; waits at most the timeout for the peer to take it.
  void send(const Frame &frame) {
    FrameWriter out(frame);
    transfer(&out, nullptr, std::string("the ") + peer_ + " to take " + kind_name(frame.kind));
  }

  Frame receive(const std::string &waiting_for) {
    Frame frame;
    receive_into(frame, waiting_for);
    return frame;
  }

  // The same into `frame`, reusing its storage (see decode_payload).
  void receive_into(Frame &frame, const std::string &waiting_for) {
    FrameReader in(frame, payload_);
    transfer(nullptr, &in, waiting_for);
    check_error(frame);
  }

  // Send `frame` while receiving the peer's next one: both sides may send
  // at once (the overlapped schedule) with frames larger than the socket
  // buffer, and neither blocks the other.
  void send_and_receive(const Frame &frame, Frame &reply, const std::string &waiting_for) {
    FrameWriter out(frame);
    FrameReader in(reply, payload_);
    transfer(&out, &in, waiting_for);
    check_error(reply);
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
  std::vector<uint8_t> payload_;  // receive buffer, kept between frames

  // Socket buffers that hold a whole exchange frame, so that a send
  // completes without waiting for the peer to read (the kernel caps the
  // request at net.core.wmem_max; smaller buffers only cost more wake-ups).
  static void size_buffers(int fd) {
    const int bytes = 4 << 20;
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  }

  // The bytes of one outgoing frame and how far they went.
  class FrameWriter {
   public:
    explicit FrameWriter(const Frame &frame) : bytes_(frame), kind_(frame.kind), iov_(bytes_.segments()) {}
    bool done() const { return next_ == iov_.size(); }
    // Write what the socket takes now; false if it took nothing (full).
    bool write_some(int fd, const std::string &peer) {
      msghdr msg{};
      msg.msg_iov = iov_.data() + next_;
      msg.msg_iovlen = std::min<size_t>(iov_.size() - next_, 1024);
      const ssize_t n = ::sendmsg(fd, &msg, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return false;
        throw ProtocolError("sending " + std::string(kind_name(kind_)) + " to the " + peer + " failed: " +
                            std::strerror(errno));
      }
      size_t left = static_cast<size_t>(n);
      while (left > 0 && next_ < iov_.size()) {
        iovec &v = iov_[next_];
        const size_t used = std::min(left, v.iov_len);
        v.iov_base = static_cast<uint8_t *>(v.iov_base) + used;
        v.iov_len -= used;
        left -= used;
        if (v.iov_len == 0) ++next_;
      }
      return n > 0;
    }

   private:
    FrameBytes bytes_;
    Kind kind_;
    std::vector<iovec> iov_;  // what is still to go (advanced in place)
    size_t next_ = 0;
  };

  // One incoming frame, read as it arrives: header, then payload.
  class FrameReader {
   public:
    FrameReader(Frame &frame, std::vector<uint8_t> &payload) : frame_(frame), payload_(payload) {}
    bool done() const { return done_; }
    // Read what the socket holds now; false if it held nothing.
    bool read_some(int fd, const std::string &peer, const std::string &waiting_for) {
      uint8_t *target = have_header_ ? payload_.data() + got_ : header_ + got_;
      const size_t want = (have_header_ ? payload_.size() : kHeaderSize) - got_;
      const ssize_t r = ::recv(fd, target, want, MSG_DONTWAIT);
      if (r == 0) throw ProtocolError("the " + peer + " closed the connection while this side waited for " + waiting_for);
      if (r < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return false;
        throw ProtocolError("receiving from the " + peer + " failed: " + std::strerror(errno));
      }
      got_ += static_cast<size_t>(r);
      if (!have_header_ && got_ == kHeaderSize) {
        try {
          payload_.resize(decode_header(header_, frame_, nfields_));
        } catch (const ProtocolError &e) {
          throw ProtocolError("malformed frame from the " + peer + " (" + waiting_for + "): " + e.what());
        }
        have_header_ = true;
        got_ = 0;
      }
      if (have_header_ && got_ == payload_.size()) {
        try {
          decode_payload(payload_.data(), payload_.size(), nfields_, frame_);
        } catch (const ProtocolError &e) {
          throw ProtocolError("malformed frame from the " + peer + " (" + waiting_for + "): " + e.what());
        }
        done_ = true;
      }
      return true;
    }

   private:
    Frame &frame_;
    std::vector<uint8_t> &payload_;
    uint8_t header_[kHeaderSize] = {};
    size_t got_ = 0;
    bool have_header_ = false, done_ = false;
    uint32_t nfields_ = 0;
  };

  // Move bytes both ways until `out` is sent and `in` is complete (either
  // may be null); the timeout runs from the last byte that moved.
  void transfer(FrameWriter *out, FrameReader *in, const std::string &waiting_for) {
    while ((out && !out->done()) || (in && !in->done())) {
      pollfd pfd{fd_, 0, 0};
      if (out && !out->done()) pfd.events |= POLLOUT;
      if (in && !in->done()) pfd.events |= POLLIN;
      const int ready = ::poll(&pfd, 1, static_cast<int>(timeout_ * 1000));
      if (ready == 0)
        throw ProtocolError("the " + peer_ + " sent nothing for " + num(timeout_) + " s while waiting for " + waiting_for);
      if (ready < 0) {
        if (errno == EINTR) continue;
        throw ProtocolError("poll failed: " + std::string(std::strerror(errno)));
      }
      // Read first: a peer that reports an error and closes is heard, not
      // mistaken for a failed send.
      if (in && !in->done() && (pfd.revents & (POLLIN | POLLHUP | POLLERR))) in->read_some(fd_, peer_, waiting_for);
      if (out && !out->done() && (pfd.revents & (POLLOUT | POLLERR))) out->write_some(fd_, peer_);
      if (out && !out->done() && !in && (pfd.revents & POLLHUP))
        throw ProtocolError("the " + peer_ + " closed the connection while this side waited for " + waiting_for);
    }
  }

  void check_error(const Frame &frame) const {
    if (frame.kind == Kind::error) {
      const Field *m = frame.find("message");
      throw ProtocolError("the " + peer_ + " reported at step " + std::to_string(frame.step) + ": " +
                          (m ? m->text : std::string("(no message)")));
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
