// Fuzz harness of the C++ protocol end (tests/test_protocol_fuzz.py), built
// with AddressSanitizer and UBSan: every case file in DIR is a byte stream
// (and, for the shared-memory cases, the content of the sender's region)
// fed to a Channel through a socket pair, then read as the named end reads
// an exchange frame (liggfoam/exchange_frames.h). Each must be rejected
// with a ProtocolError: "rejected NAME: MESSAGE" per case, "ACCEPTED NAME"
// (and exit status 1) for any that is not.
//
// Case file: one text line "END STEP COUNT CELLS SHARED\n" (END dem: the
// DEM side reading CFD_TO_DEM for ids 1..COUNT on CELLS cells; cfd: the CFD
// side reading DEM_TO_CFD; SHARED 1: the sender shares a region first),
// then for SHARED 1 the region's bytes (u64 length, then the bytes), then
// the stream's bytes.
#include <dirent.h>
#include <sys/socket.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "liggfoam/protocol.h"

namespace p = liggfoam::protocol;

namespace {

struct Case {
  std::string end;
  int64_t step = 0, count = 0, cells = 0;
  bool shared = false;
  std::vector<uint8_t> region, stream;
};

Case load(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  Case c;
  const auto eol = std::find(bytes.begin(), bytes.end(), uint8_t('\n'));
  std::istringstream head(std::string(bytes.begin(), eol));
  int shared = 0;
  head >> c.end >> c.step >> c.count >> c.cells >> shared;
  c.shared = shared != 0;
  size_t at = static_cast<size_t>(eol - bytes.begin()) + 1;
  if (c.shared) {
    uint64_t n = 0;
    std::memcpy(&n, bytes.data() + at, sizeof n);
    at += sizeof n;
    c.region.assign(bytes.begin() + at, bytes.begin() + at + n);
    at += n;
  }
  c.stream.assign(bytes.begin() + at, bytes.end());
  return c;
}

// The stream's bytes as far as the receiver takes them, then end of data.
void write_stream(int fd, const std::vector<uint8_t> &bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the receiver rejected the frame and closed
    sent += static_cast<size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
}

// The sending side: share a region (if asked) holding the case's bytes in
// its first half, write the stream, close for writing.
void send_case(int fd, const Case &c) {
  if (c.shared) {
    p::Channel mine(fd, "fuzz receiver", 2.0);
    try {
      mine.share(std::max<size_t>(c.region.size(), 4096), "liggfoam-fuzz");
      uint8_t *half = mine.outgoing(0, c.region.size());
      std::copy(c.region.begin(), c.region.end(), half);
    } catch (const p::ProtocolError &) {
    }
    write_stream(fd, c.stream);
    // Keep the region mapped until the receiver is done (it closes its end).
    char byte;
    while (::recv(fd, &byte, 1, 0) > 0) {
    }
    return;  // `mine` closes fd
  }
  write_stream(fd, c.stream);
  ::close(fd);
}

// The receiving end as the codes read: the frame, then the end's checks.
std::string receive_case(int fd, const Case &c) {
  p::Channel channel(fd, "fuzz sender", 2.0);
  try {
    if (c.shared) channel.share(4096, "liggfoam-fuzz-receiver");
    p::FrameView view;
    channel.receive_view(view, "the case's frame");
    if (c.end == "cfd") {
      p::read_particles(view, c.step, {0.0, 1e-3, 0.0});
    } else {
      std::vector<int64_t> asked(c.count);
      for (int64_t k = 0; k < c.count; ++k) asked[k] = k + 1;
      p::read_gas(view, c.step, asked, static_cast<uint64_t>(c.cells));
    }
  } catch (const p::ProtocolError &e) {
    return e.what();
  }
  return "";
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: frame_fuzz DIR\n");
    return 2;
  }
  std::vector<std::string> names;
  if (DIR *dir = ::opendir(argv[1])) {
    while (const dirent *e = ::readdir(dir)) {
      const std::string name = e->d_name;
      if (name.size() > 5 && name.compare(name.size() - 5, 5, ".case") == 0) names.push_back(name);
    }
    ::closedir(dir);
  }
  std::sort(names.begin(), names.end());
  int accepted = 0;
  for (const auto &name : names) {
    const Case c = load(std::string(argv[1]) + "/" + name);
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) return 2;
    std::thread sender(send_case, fds[1], std::cref(c));
    const std::string message = receive_case(fds[0], c);  // closes fds[0]
    sender.join();
    if (message.empty()) {
      std::printf("ACCEPTED %s\n", name.c_str());
      ++accepted;
    } else {
      std::printf("rejected %s: %s\n", name.c_str(), message.c_str());
    }
  }
  std::printf("%zu cases, %d accepted\n", names.size(), accepted);
  return accepted ? 1 : 0;
}
