// Quintic spline SPH kernel of Morris (1996), 2D normalisation, support 3h
// (SPEC.md 3.2). Reference: liggfoam.kernels.morris_quintic_2d.
#ifndef LIGGFOAM_SPH_KERNEL_H
#define LIGGFOAM_SPH_KERNEL_H

#include <cmath>

namespace liggfoam {

inline double morris_quintic_2d(double r, double h) {
  const double q = r / h;
  if (q >= 3.0) return 0.0;
  auto p5 = [](double a) { const double a2 = a * a; return a2 * a2 * a; };
  double sum = p5(3.0 - q);
  if (q < 2.0) sum -= 6.0 * p5(2.0 - q);
  if (q < 1.0) sum += 15.0 * p5(1.0 - q);
  return 7.0 / (478.0 * M_PI * h * h) * sum;
}

}  // namespace liggfoam

#endif
