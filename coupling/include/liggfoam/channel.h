// One end of a liggfoam connection (coupling/PROTOCOL.md): a Unix-domain or
// TCP stream socket with a timeout on every wait; frames sent and received
// whole, or both at once (the overlapped schedule).
#ifndef LIGGFOAM_CHANNEL_H
#define LIGGFOAM_CHANNEL_H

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
#include <memory>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "liggfoam/frame.h"
#include "liggfoam/handshake.h"
#include "liggfoam/shared_region.h"

namespace liggfoam {
namespace protocol {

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
  Channel(Channel &&o) noexcept
      : fd_(o.fd_), peer_(std::move(o.peer_)), timeout_(o.timeout_), payload_(std::move(o.payload_)),
        send_buffer_(std::move(o.send_buffer_)), mine_(std::move(o.mine_)), theirs_(std::move(o.theirs_)) {
    o.fd_ = -1;
  }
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
    const FrameBytes bytes(frame);
    FrameWriter out(bytes.segments(), frame.kind);
    transfer(&out, nullptr, std::string("the ") + peer_ + " to take " + kind_name(frame.kind));
  }

  Frame receive(const std::string &waiting_for) {
    Frame frame;
    receive_into(frame, waiting_for);
    return frame;
  }

  // The same into `frame`, reusing its storage.
  void receive_into(Frame &frame, const std::string &waiting_for) {
    FrameView view;
    receive_view(view, waiting_for);
    copy_fields(view, frame);
  }

  // The next frame read where it lies (this channel's receive buffer, or
  // the peer's shared region): valid until the next receive.
  void receive_view(FrameView &view, const std::string &waiting_for) {
    FrameReader in(payload_);
    transfer(nullptr, &in, waiting_for);
    locate(in, view, waiting_for);
  }

  // --- frames laid out in place (FrameBuilder) -------------------------------

  // Where to build the frame of this exchange step: a half of this side's
  // shared region once share() succeeded, else a buffer of this channel.
  uint8_t *outgoing(int64_t step, size_t bytes) {
    if (mine_ && bytes <= mine_->half()) return mine_->half_of(step);
    if (send_buffer_.size() < bytes) send_buffer_.resize(bytes);
    return send_buffer_.data();
  }

  // Send a frame built at `bytes` (from outgoing()): a doorbell if it lies
  // in the shared region, else the bytes themselves. With `reply`, receive
  // the peer's next frame at the same time: both sides may send at once
  // (the overlapped schedule) with frames larger than the socket buffer,
  // and neither blocks the other.
  void send_built(const uint8_t *bytes, size_t size, FrameView *reply, const std::string &waiting_for) {
    uint8_t bell[kHeaderSize];
    iovec segment{const_cast<uint8_t *>(bytes), size};
    if (mine_ && mine_->holds(bytes)) {
      std::memcpy(bell, bytes, kHeaderSize);
      const uint32_t flags = 1 + mine_->half_index(bytes);
      std::memcpy(bell + 36, &flags, sizeof flags);
      segment = iovec{bell, kHeaderSize};
    }
    const Kind kind = parse_header(bytes).kind;
    FrameWriter out(std::vector<iovec>{segment}, kind);
    FrameReader in(payload_);
    transfer(&out, reply ? &in : nullptr, reply ? waiting_for : std::string("the ") + peer_ + " to take " + kind_name(kind));
    if (reply) locate(in, *reply, waiting_for);
  }

  // Both sides call this right after agreeing on the shared-memory
  // transport: each sends the descriptor of its region for frames of up to
  // `half` bytes, and maps the peer's. Unix sockets only.
  void share(size_t half, const char *name) {
    mine_ = std::make_unique<SharedRegion>(SharedRegion::create(half, name));
    DescriptorMessage out;
    out.value = half;
    cmsghdr *c = CMSG_FIRSTHDR(&out.msg);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(sizeof(int));
    const int fd = mine_->fd();
    std::memcpy(CMSG_DATA(c), &fd, sizeof fd);
    if (::sendmsg(fd_, &out.msg, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof out.value))
      throw ProtocolError("cannot pass the shared region to the " + peer_ + ": " + std::strerror(errno));

    DescriptorMessage in;
    pollfd pfd{fd_, POLLIN, 0};
    if (::poll(&pfd, 1, static_cast<int>(timeout_ * 1000)) <= 0)
      throw ProtocolError("the " + peer_ + " did not pass its shared region within " + num(timeout_) + " s");
    const ssize_t r = ::recvmsg(fd_, &in.msg, MSG_CMSG_CLOEXEC);
    cmsghdr *rc = CMSG_FIRSTHDR(&in.msg);
    const uint64_t theirs = in.value;
    if (r != static_cast<ssize_t>(sizeof theirs) || !rc || rc->cmsg_type != SCM_RIGHTS || theirs == 0 ||
        theirs > kMaxPayload + kHeaderSize)
      throw ProtocolError("the " + peer_ + " passed no usable shared region");
    int peer_fd = -1;
    std::memcpy(&peer_fd, CMSG_DATA(rc), sizeof peer_fd);
    theirs_ = std::make_unique<SharedRegion>(SharedRegion::open(peer_fd, theirs));
  }
  bool shared() const { return mine_ != nullptr; }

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
  std::vector<uint8_t> payload_;      // receive buffer, kept between frames
  std::vector<uint8_t> send_buffer_;  // frames built in place without shared memory
  std::unique_ptr<SharedRegion> mine_, theirs_;

  // One 8-byte message with room for a file descriptor (SCM_RIGHTS).
  struct DescriptorMessage {
    uint64_t value = 0;
    iovec io{&value, sizeof value};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
    msghdr msg{};
    DescriptorMessage() {
      msg.msg_iov = &io;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
    }
    DescriptorMessage(const DescriptorMessage &) = delete;
    DescriptorMessage &operator=(const DescriptorMessage &) = delete;
  };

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
    FrameWriter(std::vector<iovec> segments, Kind kind) : kind_(kind), iov_(std::move(segments)) {}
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
      while (next_ < iov_.size() && iov_[next_].iov_len == 0) ++next_;
      return n > 0;
    }

   private:
    Kind kind_;
    std::vector<iovec> iov_;  // what is still to go (advanced in place)
    size_t next_ = 0;
  };

  // One incoming frame, read as it arrives: the header, then (unless it is
  // a shared-memory doorbell) the payload into the channel's buffer.
  class FrameReader {
   public:
    explicit FrameReader(std::vector<uint8_t> &payload) : payload_(payload) {}
    bool done() const { return done_; }
    const Header &header() const { return head_; }
    const uint8_t *header_bytes() const { return bytes_; }
    // Read what the socket holds now; false if it held nothing.
    bool read_some(int fd, const std::string &peer, const std::string &waiting_for) {
      uint8_t *target = have_header_ ? payload_.data() + got_ : bytes_ + got_;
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
          head_ = parse_header(bytes_);
        } catch (const ProtocolError &e) {
          throw ProtocolError("malformed frame from the " + peer + " (" + waiting_for + "): " + e.what());
        }
        have_header_ = true;
        got_ = 0;
        payload_.resize(head_.flags ? 0 : head_.payload);
      }
      if (have_header_ && got_ == payload_.size()) done_ = true;
      return true;
    }

   private:
    std::vector<uint8_t> &payload_;
    uint8_t bytes_[kHeaderSize] = {};
    Header head_;
    size_t got_ = 0;
    bool have_header_ = false, done_ = false;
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

  // The frame `in` announced, as a view: its payload in the receive buffer,
  // or (doorbell) in the peer's region, where its header must repeat the
  // doorbell's. ERROR frames are thrown as the peer's message.
  void locate(const FrameReader &in, FrameView &view, const std::string &waiting_for) const {
    const Header &h = in.header();
    view.kind = h.kind;
    view.step = h.step;
    view.time = h.time;
    view.count = h.count;
    try {
      const uint8_t *payload = payload_.data();
      if (h.flags) {
        if (!theirs_) throw ProtocolError("a shared-memory doorbell, but no region was shared");
        if (kHeaderSize + h.payload > theirs_->half())
          throw ProtocolError("a frame of " + std::to_string(kHeaderSize + h.payload) +
                              " bytes announced in a shared half of " + std::to_string(theirs_->half()));
        const uint8_t *frame = theirs_->half_of(h.flags - 1);
        uint8_t expected[kHeaderSize];
        std::memcpy(expected, in.header_bytes(), kHeaderSize);
        std::memset(expected + 36, 0, 4);
        if (std::memcmp(frame, expected, kHeaderSize) != 0)
          throw ProtocolError("the shared region does not hold the frame its doorbell announces");
        payload = frame + kHeaderSize;
      }
      parse_payload(payload, h.payload, h.nfields, view);
    } catch (const ProtocolError &e) {
      throw ProtocolError("malformed frame from the " + peer_ + " (" + waiting_for + "): " + e.what());
    }
    if (view.kind == Kind::error) {
      const FieldView *m = view.find("message");
      throw ProtocolError("the " + peer_ + " reported at step " + std::to_string(view.step) + ": " +
                          (m && m->type == Type::text ? std::string(reinterpret_cast<const char *>(m->data), m->nelem)
                                                      : std::string("(no message)")));
    }
  }
};

}  // namespace protocol
}  // namespace liggfoam

#endif
