// Frames of the liggfoam wire protocol, version 2 (coupling/PROTOCOL.md):
// named, typed arrays with a fixed header; encoding, checked decoding, and
// the zero-copy forms of both (FrameBuilder lays a frame out in place,
// FrameView reads one where it lies). Header-only.
#ifndef LIGGFOAM_FRAME_H
#define LIGGFOAM_FRAME_H

#include <sys/uio.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <initializer_list>
#include <string>
#include <tuple>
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

// Frame::require and FrameView::require: the field is there with this
// type, components and element count, or a ProtocolError says how not.
inline void check_field(Kind kind, const std::string &name, bool found, Type type, uint32_t ncomp, uint64_t nelem,
                        Type want_type, uint32_t want_ncomp, uint64_t want_nelem) {
  if (!found) throw ProtocolError(std::string(kind_name(kind)) + " frame lacks field '" + name + "'");
  if (type != want_type || ncomp != want_ncomp || nelem != want_nelem)
    throw ProtocolError(std::string(kind_name(kind)) + " field '" + name + "' has type " +
                        std::to_string(int(type)) + " x " + std::to_string(ncomp) + ", " + std::to_string(nelem) +
                        " elements; expected type " + std::to_string(int(want_type)) + " x " +
                        std::to_string(want_ncomp) + ", " + std::to_string(want_nelem));
}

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
    check_field(kind, name, f != nullptr, f ? f->type : type, f ? f->ncomp : 0, f ? f->nelem() : 0, type, ncomp,
                nelem);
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

// The 48-byte header. `flags` is the reserved word at offset 36: 0 on the
// wire for a frame whose payload follows; a doorbell (PROTOCOL.md, Shared
// memory) sets it to 1 + the half of the sender's region holding the frame.
struct Header {
  Kind kind = Kind::hello;
  int64_t step = 0;
  double time = 0.0;
  int64_t count = 0;
  uint32_t nfields = 0;
  uint32_t flags = 0;
  uint64_t payload = 0;
};

inline Header parse_header(const uint8_t *h) {
  using namespace detail;
  if (std::memcmp(h, kMagic, 4) != 0) throw ProtocolError("not a liggfoam frame (bad magic)");
  const uint16_t version = get<uint16_t>(h + 4);
  if (version != kVersion)
    throw ProtocolError("protocol version " + std::to_string(version) + " (or another byte order); this side speaks " +
                        std::to_string(kVersion));
  const uint16_t kind = get<uint16_t>(h + 6);
  if (kind < 1 || kind > 5) throw ProtocolError("unknown frame kind " + std::to_string(kind));
  Header out;
  out.kind = static_cast<Kind>(kind);
  out.step = get<int64_t>(h + 8);
  out.time = get<double>(h + 16);
  out.count = get<int64_t>(h + 24);
  out.nfields = get<uint32_t>(h + 32);
  out.flags = get<uint32_t>(h + 36);
  out.payload = get<uint64_t>(h + 40);
  if (out.flags > 2) throw ProtocolError("reserved header word " + std::to_string(out.flags) + " (0, 1 or 2 allowed)");
  if (out.payload > kMaxPayload)
    throw ProtocolError("payload of " + std::to_string(out.payload) + " bytes is above the 1 GiB limit");
  if (out.count < 0) throw ProtocolError("negative particle count");
  return out;
}

// Header check into `frame`; returns the payload size.
inline uint64_t decode_header(const uint8_t *h, Frame &frame, uint32_t &nfields) {
  const Header head = parse_header(h);
  if (head.flags != 0) throw ProtocolError("a shared-memory doorbell where a whole frame was expected");
  frame.kind = head.kind;
  frame.step = head.step;
  frame.time = head.time;
  frame.count = head.count;
  nfields = head.nfields;
  return head.payload;
}

// --- reading in place --------------------------------------------------------

// A field read where its bytes lie (a receive buffer, the peer's shared
// region): valid while those bytes are. Data starts 8-byte aligned when the
// frame does.
struct FieldView {
  std::string name;
  Type type = Type::f64;
  uint32_t ncomp = 1;
  uint64_t nelem = 0;
  const uint8_t *data = nullptr;
  const double *f64() const { return reinterpret_cast<const double *>(data); }
  const int64_t *i64() const { return reinterpret_cast<const int64_t *>(data); }
  uint64_t values() const { return type == Type::text ? nelem : nelem * ncomp; }
};

// Its lookups repeat Frame's on purpose: a Frame owns its fields' values,
// a FrameView points into bytes it does not own, and one template over both
// would hide which of the two a caller holds.
struct FrameView {
  Kind kind = Kind::hello;
  int64_t step = 0;
  double time = 0.0;
  int64_t count = 0;
  std::vector<FieldView> fields;

  const FieldView *find(const std::string &name) const {
    for (const auto &f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
  const FieldView &require(const std::string &name, Type type, uint32_t ncomp, uint64_t nelem) const {
    const FieldView *f = find(name);
    check_field(kind, name, f != nullptr, f ? f->type : type, f ? f->ncomp : 0, f ? f->nelem : 0, type, ncomp,
                nelem);
    return *f;
  }
};

// The fields of a payload, checked (every length within the payload, known
// types, the sizes adding up) and pointed at, not copied. The one parser:
// decode_payload copies from what it finds.
inline void parse_payload(const uint8_t *p, uint64_t size, uint32_t nfields, FrameView &view) {
  using namespace detail;
  uint64_t at = 0;
  auto need = [&](uint64_t n, const char *what) {
    if (n > size - at) throw ProtocolError(std::string("frame ends inside ") + what);
  };
  if (nfields > size / 16) throw ProtocolError("frame announces " + std::to_string(nfields) + " fields in " +
                                               std::to_string(size) + " bytes");
  view.fields.resize(nfields);
  for (uint32_t k = 0; k < nfields; ++k) {
    need(16, "a field header");
    FieldView &f = view.fields[k];
    const uint16_t name_len = get<uint16_t>(p + at);
    const uint8_t type = get<uint8_t>(p + at + 2);
    f.ncomp = get<uint32_t>(p + at + 4);
    f.nelem = get<uint64_t>(p + at + 8);
    at += 16;
    if (name_len == 0 || name_len > 64) throw ProtocolError("field name length " + std::to_string(name_len));
    if (type < 1 || type > 3) throw ProtocolError("unknown field type " + std::to_string(type));
    const uint8_t reserved = get<uint8_t>(p + at - 13);
    if (reserved != 0) throw ProtocolError("field reserved byte " + std::to_string(reserved) + " (must be 0)");
    f.type = static_cast<Type>(type);
    if (f.ncomp == 0 || f.ncomp > 16) throw ProtocolError("field with " + std::to_string(f.ncomp) + " components");
    need(padded(name_len), "a field name");
    f.name.assign(reinterpret_cast<const char *>(p + at), name_len);
    at += padded(name_len);
    if (f.nelem > kMaxPayload) throw ProtocolError("field '" + f.name + "' is too large");
    const uint64_t bytes = f.type == Type::text ? f.nelem : f.nelem * f.ncomp * 8;
    need(padded(bytes), "field data");
    f.data = p + at;
    at += padded(bytes);
  }
  if (at != size) throw ProtocolError("payload size " + std::to_string(size) + " does not match its fields (" +
                                      std::to_string(at) + " bytes)");
}

// Fields into `frame`, reusing the storage of the fields it already holds
// (a receiver that keeps its frame between exchanges allocates nothing).
inline void copy_fields(const FrameView &view, Frame &frame) {
  frame.kind = view.kind;
  frame.step = view.step;
  frame.time = view.time;
  frame.count = view.count;
  frame.fields.resize(view.fields.size());
  for (size_t k = 0; k < view.fields.size(); ++k) {
    const FieldView &v = view.fields[k];
    Field &f = frame.fields[k];
    f.name = v.name;
    f.type = v.type;
    f.ncomp = v.ncomp;
    f.f64.clear();
    f.i64.clear();
    f.text.clear();
    if (v.type == Type::f64) f.f64.assign(v.f64(), v.f64() + v.values());
    else if (v.type == Type::i64) f.i64.assign(v.i64(), v.i64() + v.values());
    else f.text.assign(reinterpret_cast<const char *>(v.data), v.nelem);
  }
}

inline void decode_payload(const uint8_t *p, uint64_t size, uint32_t nfields, Frame &frame) {
  FrameView view;
  view.kind = frame.kind;
  view.step = frame.step;
  view.time = frame.time;
  view.count = frame.count;
  parse_payload(p, size, nfields, view);
  copy_fields(view, frame);
}

// --- writing in place --------------------------------------------------------

// Lays a frame out in a buffer the caller owns (a send buffer, this side's
// shared region): each field is reserved in order and then filled where it
// lies; finish() writes the header. Bytes as encode() gives for the same
// content.
class FrameBuilder {
 public:
  FrameBuilder(uint8_t *buffer, size_t capacity, Kind kind, int64_t step, double time, int64_t count)
      : buf_(buffer), capacity_(capacity), kind_(kind), step_(step), time_(time), count_(count) {}

  double *reals(const std::string &name, uint32_t ncomp, uint64_t nelem) {
    return reinterpret_cast<double *>(reserve(name, Type::f64, ncomp, nelem));
  }
  int64_t *ints(const std::string &name, uint32_t ncomp, uint64_t nelem) {
    return reinterpret_cast<int64_t *>(reserve(name, Type::i64, ncomp, nelem));
  }
  // The whole frame's size in bytes, header included.
  size_t finish() {
    using namespace detail;
    if (capacity_ < kHeaderSize) throw ProtocolError("a frame buffer of " + std::to_string(capacity_) + " bytes");
    uint8_t *h = buf_;
    std::memcpy(h, kMagic, 4);
    set<uint16_t>(h + 4, kVersion);
    set<uint16_t>(h + 6, static_cast<uint16_t>(kind_));
    set<int64_t>(h + 8, step_);
    set<double>(h + 16, time_);
    set<int64_t>(h + 24, count_);
    set<uint32_t>(h + 32, nfields_);
    set<uint32_t>(h + 36, 0);
    set<uint64_t>(h + 40, at_ - kHeaderSize);
    return at_;
  }
  // Bytes of a frame holding fields of (name, components, elements).
  static size_t size_of(std::initializer_list<std::tuple<const char *, uint32_t, uint64_t>> fields) {
    size_t n = kHeaderSize;
    for (const auto &[name, ncomp, nelem] : fields) n += 16 + detail::padded(std::strlen(name)) + 8 * ncomp * nelem;
    return n;
  }

 private:
  uint8_t *buf_;
  size_t capacity_, at_ = kHeaderSize;
  Kind kind_;
  int64_t step_;
  double time_;
  int64_t count_;
  uint32_t nfields_ = 0;

  template <typename T> static void set(uint8_t *p, T v) { std::memcpy(p, &v, sizeof v); }
  uint8_t *reserve(const std::string &name, Type type, uint32_t ncomp, uint64_t nelem) {
    using namespace detail;
    if (name.empty() || name.size() > 64) throw ProtocolError("field name '" + name + "' must be 1-64 bytes");
    const size_t bytes = 8 * static_cast<size_t>(ncomp) * nelem;
    const size_t need = 16 + padded(name.size()) + bytes;
    if (at_ + need > capacity_)
      throw ProtocolError("frame field '" + name + "' needs " + std::to_string(at_ + need) +
                          " bytes, the buffer holds " + std::to_string(capacity_));
    uint8_t *p = buf_ + at_;
    set<uint16_t>(p, static_cast<uint16_t>(name.size()));
    set<uint8_t>(p + 2, static_cast<uint8_t>(type));
    set<uint8_t>(p + 3, 0);
    set<uint32_t>(p + 4, ncomp);
    set<uint64_t>(p + 8, nelem);
    std::memset(p + 16, 0, padded(name.size()));
    std::memcpy(p + 16, name.data(), name.size());
    at_ += need;
    ++nfields_;
    return p + 16 + padded(name.size());
  }
};

inline Frame decode(const std::vector<uint8_t> &bytes) {
  if (bytes.size() < kHeaderSize) throw ProtocolError("frame shorter than its header");
  Frame frame;
  uint32_t nfields = 0;
  const uint64_t size = decode_header(bytes.data(), frame, nfields);
  if (bytes.size() - kHeaderSize != size) throw ProtocolError("frame length does not match its payload size");
  decode_payload(bytes.data() + kHeaderSize, size, nfields, frame);
  return frame;
}

// Check the step and kind of a received exchange frame.
// (A Frame or a FrameView.)
template <typename AnyFrame>
void expect(const AnyFrame &f, Kind kind, int64_t step, const std::string &peer) {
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
