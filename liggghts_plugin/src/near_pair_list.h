// The pairs of spheres whose surfaces are closer than a reach, for a pair
// style that brings its own list: pairs (i, j) of an owned atom i and an
// atom j, owned (each such pair once) or a ghost (on the owner's side, as
// LAMMPS's half lists without newton). Pairs of two owned atoms come first.
//
// Why not a LIGGGHTS list: LIGGGHTS bins the box in bins of half the
// cut-off and visits five bins in each direction, so a slab one particle
// thick costs 125 bin visits per atom where 9 hold atoms; these bins are one
// cut-off wide over the atoms' own bounding box, so such a slab is one layer
// and an atom looks into at most 5 bins (14 in a 3D bed: half the stencil).
#ifndef LIGGFOAM_NEAR_PAIR_LIST_H
#define LIGGFOAM_NEAR_PAIR_LIST_H

#include <cstddef>
#include <vector>

namespace liggfoam {

class NearPairList {
 public:
  // x: three coordinates per atom, the first `nlocal` of the `nall` atoms
  // owned. Lists the pairs whose centre distance is below r_i + r_j + reach.
  void build(const double *x, const double *radius, int nlocal, int nall, double reach);

  std::size_t size() const { return first_.size(); }
  std::size_t both_owned() const { return both_owned_; }  // pairs [0, both_owned()) have j owned
  const int *first() const { return first_.data(); }    // i, owned
  const int *second() const { return second_.data(); }  // j

 private:
  std::vector<int> first_, second_;
  std::size_t both_owned_ = 0;
  std::vector<int> ghost_first_, ghost_second_;        // owned-ghost pairs while building
  std::vector<int> bin_of_, bin_start_;  // counting sort of the atoms into bins
  std::vector<int> slot_atom_;           // the atoms in bin order
  std::vector<double> slot_data_;        // x, y, z, radius per slot
  std::vector<int> candidates_;          // slots within reach of the slot being scanned
};

}  // namespace liggfoam

#endif
