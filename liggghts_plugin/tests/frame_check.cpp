// Protocol conformance harness for tests/test_protocol.py:
//   frame_check recode FILE          decode FILE with the C++ code, encode it again to stdout
//   frame_check hello MINE THEIRS    print mismatch(MINE, THEIRS) of two HELLO frames ("" if they agree)
//   frame_check build FILE           decode FILE, lay it out again with FrameBuilder (numeric fields) to stdout
// Errors (malformed frames) go to stderr with exit status 1.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "liggfoam/protocol.h"

namespace {
std::vector<uint8_t> slurp(const char *path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

int main(int argc, char **argv) {
  namespace p = liggfoam::protocol;
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "recode" && argc == 3) {
      const std::vector<uint8_t> out = p::encode(p::decode(slurp(argv[2])));
      std::fwrite(out.data(), 1, out.size(), stdout);
      return 0;
    }
    if (cmd == "build" && argc == 3) {
      const p::Frame f = p::decode(slurp(argv[2]));
      std::vector<uint8_t> out(p::encode(f).size());
      p::FrameBuilder b(out.data(), out.size(), f.kind, f.step, f.time, f.count);
      for (const auto &field : f.fields) {
        if (field.type == p::Type::f64) std::copy(field.f64.begin(), field.f64.end(), b.reals(field.name, field.ncomp, field.nelem()));
        else if (field.type == p::Type::i64) std::copy(field.i64.begin(), field.i64.end(), b.ints(field.name, field.ncomp, field.nelem()));
        else throw p::ProtocolError("FrameBuilder lays out numeric fields only");
      }
      const size_t size = b.finish();
      std::fwrite(out.data(), 1, size, stdout);
      return 0;
    }
    if (cmd == "hello" && argc == 4) {
      const p::Hello mine = p::Hello::from(p::decode(slurp(argv[2])));
      const p::Hello theirs = p::Hello::from(p::decode(slurp(argv[3])));
      std::printf("%s\n", p::mismatch(mine, theirs).c_str());
      return 0;
    }
    std::fprintf(stderr, "usage: frame_check recode FILE | build FILE | hello MINE THEIRS\n");
    return 2;
  } catch (const p::ProtocolError &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
