// What several drag laws share: the slip's magnitude, Schiller and
// Naumann's single-sphere coefficient, and Re^p from a per-particle cache.
// Internal to the drag laws' files.
#ifndef LIGGFOAM_DRAG_LAW_COMMON_H
#define LIGGFOAM_DRAG_LAW_COMMON_H

#include <cmath>

#include "drag_laws.h"

namespace liggfoam {
namespace drag_detail {

inline double norm(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// The binomial series of (Re / Re_ref)^P to the fourth order in x =
// Re / Re_ref - 1, and where it serves (|x| <= 0.5 %): one home for both
// the particle-by-particle and the batch evaluation, so that both give the
// same bits.
template <int Numerator, int Denominator>
struct ReynoldsSeries {
  static constexpr double p = static_cast<double>(Numerator) / Denominator;
  static constexpr double c1 = p, c2 = c1 * (p - 1.0) / 2.0, c3 = c2 * (p - 2.0) / 3.0, c4 = c3 * (p - 3.0) / 4.0;
  static double offset(double re, double inverse_reference) { return re * inverse_reference - 1.0; }
  static bool serves(double x) { return std::fabs(x) <= 5e-3; }
  static double value(double x, double reference_power) {
    return reference_power * (1.0 + x * (c1 + x * (c2 + x * (c3 + x * c4))));
  }
};

// Re^P for Re > 0, from the cache where Re is within 0.5 % of its reference.
template <int Numerator, int Denominator>
double reynolds_power(double re, double *cache) {
  using Series = ReynoldsSeries<Numerator, Denominator>;
  if (cache) {
    const double x = Series::offset(re, cache[RE_INVERSE_REFERENCE]);
    if (Series::serves(x)) return Series::value(x, cache[RE_REFERENCE_POWER]);
  }
  const double value = std::pow(re, Series::p);
  if (cache) {
    cache[RE_INVERSE_REFERENCE] = 1.0 / re;
    cache[RE_REFERENCE_POWER] = value;
  }
  return value;
}

// A batch loop's versions for the processor at hand, chosen when the
// program starts (the build's baseline is SSE2). Each is the same
// operations lane by lane: the plugin is compiled without fused
// multiply-adds (-ffp-contract=off), so every version gives the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LIGGFOAM_BATCH_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define LIGGFOAM_BATCH_CLONES
#endif

// Re^P over a batch, as reynolds_power gives it particle by particle: first
// the cached series for every particle (a loop that vectorises), which is
// the value wherever its reference holds; then, where it does not and Re >
// 0, pow and a renewed cache. power: Re^P out (n values).
template <int Numerator, int Denominator>
LIGGFOAM_BATCH_CLONES void reynolds_series(int n, const double *__restrict re, const double *__restrict inverse,
                                           const double *__restrict reference, double *__restrict power) {
  using Series = ReynoldsSeries<Numerator, Denominator>;
  for (int i = 0; i < n; ++i) power[i] = Series::value(Series::offset(re[i], inverse[i]), reference[i]);
}

template <int Numerator, int Denominator>
void reynolds_powers(int n, const double *re, double *const cache[RE_CACHE_SIZE], double *power) {
  using Series = ReynoldsSeries<Numerator, Denominator>;
  double *inverse = cache[RE_INVERSE_REFERENCE], *reference = cache[RE_REFERENCE_POWER];
  reynolds_series<Numerator, Denominator>(n, re, inverse, reference, power);
  for (int i = 0; i < n; ++i) {
    if (!(re[i] > 0.0) || Series::serves(Series::offset(re[i], inverse[i]))) continue;
    power[i] = std::pow(re[i], Series::p);
    inverse[i] = 1.0 / re[i];
    reference[i] = power[i];
  }
}

// C_d |u-v| of Schiller and Naumann at Re = eps rho |u-v| d_p / mu:
// 24 mu / (eps rho d_p) (1 + 0.15 Re^0.687) below Re = 1000, 0.44 |u-v| above.
inline double schiller_naumann_cd_speed(double speed, double eps, double d_p, const GasProperties &gas,
                                        double *cache) {
  const double re = eps * gas.density * speed * d_p / gas.viscosity;
  return re < 1000.0
      ? 24.0 * gas.viscosity / (eps * gas.density * d_p) * (1.0 + 0.15 * (re > 0.0 ? reynolds_power<687, 1000>(re, cache) : 0.0))
      : 0.44 * speed;
}

}  // namespace drag_detail
}  // namespace liggfoam

#endif
