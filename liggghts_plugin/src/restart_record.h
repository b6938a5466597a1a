// A fix's global state in a LIGGGHTS restart file: numbers and texts in
// order, written by rank 0 as LIGGGHTS expects (the byte count, then the
// bytes) and read back from the buffer LIGGGHTS hands to Fix::restart.
#ifndef LIGGFOAM_RESTART_RECORD_H
#define LIGGFOAM_RESTART_RECORD_H

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace liggfoam {

class RestartRecord {
 public:
  RestartRecord &put(double v) {
    append(&v, sizeof v);
    return *this;
  }
  RestartRecord &put_text(const std::string &text) {
    const uint64_t n = text.size();
    append(&n, sizeof n);
    append(text.data(), text.size());
    return *this;
  }
  void write(std::FILE *fp) const {
    const int size = static_cast<int>(bytes_.size());
    std::fwrite(&size, sizeof size, 1, fp);
    std::fwrite(bytes_.data(), 1, bytes_.size(), fp);
  }

  // Reading, in the order written.
  explicit RestartRecord(const char *buf = nullptr) : read_(buf) {}
  double get() {
    double v;
    std::memcpy(&v, read_, sizeof v);
    read_ += sizeof v;
    return v;
  }
  std::string get_text() {
    uint64_t n;
    std::memcpy(&n, read_, sizeof n);
    read_ += sizeof n;
    std::string text(read_, n);
    read_ += n;
    return text;
  }

 private:
  std::vector<char> bytes_;
  const char *read_;
  void append(const void *p, size_t n) {
    const char *c = static_cast<const char *>(p);
    bytes_.insert(bytes_.end(), c, c + n);
  }
};

}  // namespace liggfoam

#endif
