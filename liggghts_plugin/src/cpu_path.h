// Which vector path a hot loop of the plugin takes: the widest the
// processor has, or a narrower one that an environment variable names
// (`scalar` or `avx2`), so that a test can compare the paths' bits. Each
// loop asks once, while the program's statics are made, which may be
// before libgcc has probed the processor: hence __builtin_cpu_init.
// AVX-512 here means its foundation and doubleword-quadword parts (F, DQ).
#ifndef LIGGFOAM_CPU_PATH_H
#define LIGGFOAM_CPU_PATH_H

#include <algorithm>
#include <cstdlib>
#include <string>

namespace liggfoam {

enum class CpuPath { scalar, avx2, avx512 };

inline CpuPath cpu_path(const char *variable) {
  CpuPath widest = CpuPath::scalar;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) widest = CpuPath::avx512;
  else if (__builtin_cpu_supports("avx2")) widest = CpuPath::avx2;
#endif
  const char *asked = std::getenv(variable);
  const std::string name = asked ? asked : "";
  const CpuPath wanted = name == "scalar" ? CpuPath::scalar : name == "avx2" ? CpuPath::avx2 : widest;
  return std::min(wanted, widest);
}

}  // namespace liggfoam

#endif
