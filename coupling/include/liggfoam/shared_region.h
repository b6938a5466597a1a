// A memory region two processes of one machine share (memfd, passed over the
// Unix socket): each side writes its outgoing frames into its own region and
// only a 48-byte doorbell goes through the socket (coupling/PROTOCOL.md,
// Shared memory). Two halves, by step parity, so that a frame is never
// overwritten while the peer may still read it.
#ifndef LIGGFOAM_SHARED_REGION_H
#define LIGGFOAM_SHARED_REGION_H

#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include "liggfoam/frame.h"

namespace liggfoam {
namespace protocol {

class SharedRegion {
 public:
  // This side's region of two halves of `half` bytes each, for writing.
  static SharedRegion create(size_t half, const char *name) {
    const int fd = ::memfd_create(name, MFD_CLOEXEC);
    if (fd < 0) throw ProtocolError(std::string("memfd_create failed: ") + std::strerror(errno));
    if (::ftruncate(fd, static_cast<off_t>(2 * half)) != 0) {
      ::close(fd);
      throw ProtocolError("cannot size a shared region of " + std::to_string(2 * half) + " bytes: " +
                          std::strerror(errno));
    }
    return SharedRegion(fd, half, PROT_READ | PROT_WRITE);
  }
  // The peer's region (its file descriptor, received), for reading only.
  static SharedRegion open(int fd, size_t half) { return SharedRegion(fd, half, PROT_READ); }

  SharedRegion(const SharedRegion &) = delete;
  SharedRegion &operator=(const SharedRegion &) = delete;
  SharedRegion(SharedRegion &&o) noexcept : fd_(o.fd_), half_(o.half_), data_(o.data_) {
    o.fd_ = -1;
    o.data_ = nullptr;
  }
  ~SharedRegion() {
    if (data_) ::munmap(data_, 2 * half_);
    if (fd_ >= 0) ::close(fd_);
  }

  int fd() const { return fd_; }
  size_t half() const { return half_; }
  // The half for frames of this step (by parity).
  uint8_t *half_of(int64_t step) const { return data_ + (step & 1) * half_; }
  int half_index(const uint8_t *p) const { return p >= data_ + half_ ? 1 : 0; }
  bool holds(const uint8_t *p) const { return data_ && p >= data_ && p < data_ + 2 * half_; }

 private:
  SharedRegion(int fd, size_t half, int prot) : fd_(fd), half_(half) {
    void *p = ::mmap(nullptr, 2 * half, prot, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      ::close(fd);
      throw ProtocolError("cannot map a shared region of " + std::to_string(2 * half) + " bytes: " +
                          std::strerror(errno));
    }
    data_ = static_cast<uint8_t *>(p);
  }
  int fd_;
  size_t half_;
  uint8_t *data_ = nullptr;
};

}  // namespace protocol
}  // namespace liggfoam

#endif
