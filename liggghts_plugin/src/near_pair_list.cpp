#include "near_pair_list.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace liggfoam {

// Just over 100 lines on purpose: the binning and the pair search of a
// build walk the same bins, kept in one body (a build is on the DEM step's
// hot path every few tens of steps).
void NearPairList::build(const double *x, const double *radius, int nlocal, int nall, double reach) {
  first_.clear();
  second_.clear();
  ghost_first_.clear();
  ghost_second_.clear();
  both_owned_ = 0;
  if (nall == 0) return;

  double lo[3] = {x[0], x[1], x[2]}, hi[3] = {x[0], x[1], x[2]};
  double largest = 0.0;
  for (int i = 0; i < nall; ++i) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[3 * i + d]);
      hi[d] = std::max(hi[d], x[3 * i + d]);
    }
    largest = std::max(largest, radius[i]);
  }
  // Bins at least one cut-off wide: a pair is in the same or an adjacent bin.
  const double cut = 2.0 * largest + reach;
  int n[3];
  for (int d = 0; d < 3; ++d) n[d] = std::max(1, static_cast<int>(std::min((hi[d] - lo[d]) / cut, 1e6)));
  // A far stray atom must not ask for more bins than atoms: coarser bins
  // stay correct (wider than the cut-off), only slower.
  const double most = 4.0 * nall + 64.0;
  while (static_cast<double>(n[0]) * n[1] * n[2] > most) {
    const int d = n[0] >= n[1] && n[0] >= n[2] ? 0 : n[1] >= n[2] ? 1 : 2;
    n[d] = (n[d] + 1) / 2;
  }
  double inverse[3];
  for (int d = 0; d < 3; ++d) inverse[d] = n[d] / std::max(hi[d] - lo[d], 1e-300);
  auto cell = [&](int i, int d) {
    return std::min(static_cast<int>((x[3 * i + d] - lo[d]) * inverse[d]), n[d] - 1);
  };
  const int nbins = n[0] * n[1] * n[2];
  bin_of_.resize(nall);
  bin_start_.assign(static_cast<std::size_t>(nbins) + 1, 0);
  for (int i = 0; i < nall; ++i) {
    bin_of_[i] = cell(i, 0) + n[0] * (cell(i, 1) + n[1] * cell(i, 2));
    ++bin_start_[bin_of_[i] + 1];
  }
  for (int b = 0; b < nbins; ++b) bin_start_[b + 1] += bin_start_[b];
  // Slots: the atoms in bin order, with copies of their places and radii
  // so that the scans below read contiguous memory.
  slot_atom_.resize(nall);
  slot_data_.resize(4 * static_cast<std::size_t>(nall));
  {
    std::vector<int> fill(bin_start_.begin(), bin_start_.end() - 1);
    for (int i = 0; i < nall; ++i) {
      const int m = fill[bin_of_[i]]++;
      slot_atom_[m] = i;
      for (int d = 0; d < 3; ++d) slot_data_[4 * m + d] = x[3 * i + d];
      slot_data_[4 * m + 3] = radius[i];
    }
  }

  // Each pair once: from a slot to the rest of its bin and the next bin of
  // its row (one run of slots), the three bins of the row above, and the
  // three rows of three bins of the layer above (a run each).
  std::vector<int> &found = candidates_;
  std::size_t pending = 0;  // how many of them the current slot has
  auto scan = [&](int a, int from, int to) {
    if (from >= to) return;
    if (found.size() < static_cast<std::size_t>(to - from) + pending) found.resize(to - from + pending + 64);
    const double *p = &slot_data_[4 * static_cast<std::size_t>(a)];
    for (int c = from; c < to; ++c) {  // branch-free: the distance test mispredicts as a branch
      const double *q = &slot_data_[4 * static_cast<std::size_t>(c)];
      const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2], within = p[3] + q[3] + reach;
      found[pending] = c;
      pending += dx * dx + dy * dy + dz * dz < within * within;
    }
  };
  auto run = [&](int bx, int by, int bz) {  // slots of bins bx-1 .. bx+1 of row (by, bz), clipped
    if (by < 0 || by >= n[1] || bz >= n[2]) return std::pair<int, int>(0, 0);
    const int row = n[0] * (by + n[1] * bz);
    return std::pair<int, int>(bin_start_[row + std::max(bx - 1, 0)], bin_start_[row + std::min(bx + 1, n[0] - 1) + 1]);
  };
  for (int bz = 0; bz < n[2]; ++bz)
    for (int by = 0; by < n[1]; ++by)
      for (int bx = 0; bx < n[0]; ++bx) {
        const int b = bx + n[0] * (by + n[1] * bz);
        const int row_end = bin_start_[bx + 1 < n[0] ? b + 2 : b + 1];
        const std::pair<int, int> runs[4] = {run(bx, by + 1, bz), run(bx, by - 1, bz + 1), run(bx, by, bz + 1),
                                             run(bx, by + 1, bz + 1)};
        for (int a = bin_start_[b]; a < bin_start_[b + 1]; ++a) {
          pending = 0;
          scan(a, a + 1, row_end);
          for (const auto &r : runs) scan(a, r.first, r.second);
          const int ia = slot_atom_[a];
          for (std::size_t k = 0; k < pending; ++k) {
            const int ib = slot_atom_[found[k]];
            if (ia < nlocal && ib < nlocal) {
              first_.push_back(std::min(ia, ib));
              second_.push_back(std::max(ia, ib));
            } else if (ia < nlocal || ib < nlocal) {  // two ghosts: another rank's pair
              ghost_first_.push_back(ia < nlocal ? ia : ib);
              ghost_second_.push_back(ia < nlocal ? ib : ia);
            }
          }
        }
      }
  both_owned_ = first_.size();
  first_.insert(first_.end(), ghost_first_.begin(), ghost_first_.end());
  second_.insert(second_.end(), ghost_second_.begin(), ghost_second_.end());
}

}  // namespace liggfoam
