// Bilinear interpolation on a tensor grid of nodes (increasing xs, ys) with
// values stored x fastest; constant beyond the outermost nodes. The gas side
// builds its nodes from cell centres plus boundary faces (so that a wall's
// no-slip value is met at the wall); the DEM side's cell files use centres.
#ifndef LIGGFOAM_TENSOR_GRID_H
#define LIGGFOAM_TENSOR_GRID_H

#include <algorithm>
#include <cmath>
#include <vector>

namespace liggfoam {

struct BilinearWeights {
  int i0, i1, j0, j1;
  double w00, w10, w01, w11;
};

inline int bracket(const std::vector<double> &nodes, double x) {
  // Index k with nodes[k] <= x < nodes[k + 1], clamped to [0, n - 2]. The
  // first guess assumes the spacing of the interior nodes (exact but for
  // rounding on the grids of this toolkit: cell centres between two
  // boundary faces); the walk makes it exact for any increasing nodes.
  const int n = static_cast<int>(nodes.size());
  const int last = std::max(n - 2, 0);
  int k = 0;
  if (n >= 4) {
    const double guess = 1.0 + std::floor((x - nodes[1]) / (nodes[2] - nodes[1]));
    k = !(guess > 0.0) ? 0 : guess >= last ? last : static_cast<int>(guess);
  }
  while (k > 0 && x < nodes[k]) --k;
  while (k < last && x >= nodes[k + 1]) ++k;
  return k;
}

inline BilinearWeights bilinear_weights(const std::vector<double> &xs, const std::vector<double> &ys,
                                        double x, double y) {
  BilinearWeights w{};
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  w.i0 = bracket(xs, x);
  w.j0 = bracket(ys, y);
  w.i1 = std::min(w.i0 + 1, nx - 1);
  w.j1 = std::min(w.j0 + 1, ny - 1);
  const double tx = w.i1 == w.i0 ? 0.0 : std::clamp((x - xs[w.i0]) / (xs[w.i1] - xs[w.i0]), 0.0, 1.0);
  const double ty = w.j1 == w.j0 ? 0.0 : std::clamp((y - ys[w.j0]) / (ys[w.j1] - ys[w.j0]), 0.0, 1.0);
  w.w00 = (1 - tx) * (1 - ty);
  w.w10 = tx * (1 - ty);
  w.w01 = (1 - tx) * ty;
  w.w11 = tx * ty;
  return w;
}

// Apply weights to `ncomp` interleaved components on nx nodes across:
// values[(i + nx j) * ncomp + c]. (Weights found once serve every field.)
inline void apply_weights(const BilinearWeights &w, int nx, const std::vector<double> &values, int ncomp,
                          double *out) {
  for (int c = 0; c < ncomp; ++c) {
    out[c] = w.w00 * values[(w.i0 + nx * w.j0) * ncomp + c] + w.w10 * values[(w.i1 + nx * w.j0) * ncomp + c] +
             w.w01 * values[(w.i0 + nx * w.j1) * ncomp + c] + w.w11 * values[(w.i1 + nx * w.j1) * ncomp + c];
  }
}

inline void interpolate(const std::vector<double> &xs, const std::vector<double> &ys,
                        const std::vector<double> &values, int ncomp, double x, double y, double *out) {
  apply_weights(bilinear_weights(xs, ys, x, y), static_cast<int>(xs.size()), values, ncomp, out);
}

}  // namespace liggfoam

#endif
