// Quintic spline SPH kernel of Morris (1996), 2D normalisation, support 3h
// (the study's PCDD kernel). Reference: liggfoam.kernels.morris_quintic_2d.
#ifndef LIGGFOAM_SPH_KERNEL_H
#define LIGGFOAM_SPH_KERNEL_H

#include <cmath>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace liggfoam {

// max(a, 0) without a branch: GCC turns a ternary into a jump once inlined
// into a loop, and q's segment of the kernel is unpredictable.
inline double positive_part(double a) {
#ifdef __SSE2__
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_setzero_pd()));
#else
  return std::fmax(a, 0.0);  // one instruction where there is no SSE2 (e.g. fmaxnm)
#endif
}

// The kernel's shape, W(q h) * 478 pi h^2 / 7, branch-free so that the
// neighbourhood loops vectorise: (3-q)+^5 - 6 (2-q)+^5 + 15 (1-q)+^5, which
// is 0 from q = 3 on.
inline double morris_quintic_2d_shape(double q) {
  auto p5 = [](double a) {
    a = positive_part(a);
    const double a2 = a * a;
    return a2 * a2 * a;
  };
  return p5(3.0 - q) - 6.0 * p5(2.0 - q) + 15.0 * p5(1.0 - q);
}

// The 2D normalisation 7 / (478 pi h^2), so that W integrates to 1 over the plane.
inline double morris_quintic_2d_norm(double h) { return 7.0 / (478.0 * M_PI * h * h); }

inline double morris_quintic_2d(double r, double h) {
  return morris_quintic_2d_norm(h) * morris_quintic_2d_shape(r / h);
}

}  // namespace liggfoam

#endif
