// fix pcdd/drag's forces of a DEM step: the chosen law's drag at the
// current slip, times the correction's factor, and -V_p grad(p), added to
// every particle of the group.
//
// What a step needs besides the particles' velocities changes only at an
// update of the neighbourhood (the gas, the porosity factors, d_p): it is
// gathered from the per-particle rows once, into columns over the group
// (the step columns), and read from there by every step until the next
// update, or until LIGGGHTS moves, adds or removes atoms. A step then reads
// those columns and the velocities, and writes its results to the rows (so
// that the rows are current for every reader at every step) and its Re^p
// cache and drag sums to the columns and the rows.
#include "fix_pcdd_drag.h"

#include <algorithm>
#include <cmath>

#include "atom.h"

namespace liggfoam {

void FixPcddDrag::load_step_columns() {
  const int *mask = atom->mask;
  const double *radius = atom->radius;
  StepColumns &s = step_;
  s.atoms.clear();
  for (int i = 0; i < atom->nlocal; ++i)
    if (mask[i] & groupbit) s.atoms.push_back(i);
  const int n = static_cast<int>(s.atoms.size());
  s.n = n;
  s.values.resize(static_cast<std::size_t>(StepColumns::N_VALUES) * std::max(n, 1));
  double *c[StepColumns::N_VALUES];
  for (int k = 0; k < StepColumns::N_VALUES; ++k) c[k] = s.column(k);
  for (int m = 0; m < n; ++m) {
    const int i = s.atoms[m];
    const double *row = per_atom_[i];
    // V_p grad p as the force's expression forms it (the same product).
    const double volume = 4.0 / 3.0 * M_PI * radius[i] * radius[i] * radius[i];
    for (int k = 0; k < 3; ++k) {
      c[StepColumns::GAS_X + k][m] = row[GAS_UX + k];
      c[StepColumns::VOLUME_GRADP_X + k][m] = volume * row[GRADP_X + k];
      c[StepColumns::DRAG_SUM_X + k][m] = row[DRAG_SUM_X + k];
    }
    c[StepColumns::A][m] = row[FACTOR_A];
    c[StepColumns::B][m] = row[FACTOR_B];
    c[StepColumns::H][m] = row[FACTOR_H];
    c[StepColumns::D_P][m] = 2.0 * radius[i];
    for (int k = 0; k < RE_CACHE_SIZE; ++k) c[StepColumns::CACHE + k][m] = row[RE_CACHE + k];
  }
  s.current = true;
}

void FixPcddDrag::add_drag_forces() {
  if (!step_.current) load_step_columns();
  StepColumns &s = step_;
  const bool restart = drag_sum_steps_ == 0;  // the first evaluation since reset_drag_sums()
  // LAMMPS's per-atom arrays and the fix's rows are contiguous: indexed from
  // their first row, so that no row pointer is loaded per atom, and through
  // restrict pointers, so that the compiler need not reload a column's
  // address after every store.
  const double *__restrict v = atom->v[0];
  double *__restrict f = atom->f[0];
  double *__restrict rows = per_atom_[0];
  // The law sees the columns in blocks (drag_laws.h: a loop over them
  // vectorises), a few hundred particles each so that the slip and the
  // law's intermediate values stay in the core's caches.
  constexpr int BLOCK = 512;
  enum { SX, SY, SZ, OUT_X = 3, WORK = 6, N_SCRATCH = 9 };
  block_scratch_.resize(static_cast<std::size_t>(N_SCRATCH) * BLOCK);
  double *scratch[N_SCRATCH];
  for (int k = 0; k < N_SCRATCH; ++k) scratch[k] = block_scratch_.data() + static_cast<std::size_t>(k) * BLOCK;
  const double *__restrict gas_x = s.column(StepColumns::GAS_X), *__restrict gas_y = s.column(StepColumns::GAS_Y),
                           *__restrict gas_z = s.column(StepColumns::GAS_Z);
  const double *__restrict vg_x = s.column(StepColumns::VOLUME_GRADP_X),
                           *__restrict vg_y = s.column(StepColumns::VOLUME_GRADP_Y),
                           *__restrict vg_z = s.column(StepColumns::VOLUME_GRADP_Z);
  const double *__restrict h = s.column(StepColumns::H);
  double *__restrict sum_x = s.column(StepColumns::DRAG_SUM_X), *__restrict sum_y = s.column(StepColumns::DRAG_SUM_Y),
                     *__restrict sum_z = s.column(StepColumns::DRAG_SUM_Z);
  for (int first = 0; first < s.n; first += BLOCK) {
    const int n = std::min(BLOCK, s.n - first);
    const int *__restrict atoms = s.atoms.data() + first;
    double *__restrict slip_x = scratch[SX], *__restrict slip_y = scratch[SY], *__restrict slip_z = scratch[SZ];
    for (int m = 0; m < n; ++m) {
      const double *vi = v + 3 * static_cast<std::size_t>(atoms[m]);
      slip_x[m] = gas_x[first + m] - vi[0];
      slip_y[m] = gas_y[first + m] - vi[1];
      slip_z[m] = gas_z[first + m] - vi[2];
    }
    double *cache[RE_CACHE_SIZE];
    for (int k = 0; k < RE_CACHE_SIZE; ++k) cache[k] = s.column(StepColumns::CACHE + k) + first;
    const DragBatch batch{n,
                          {slip_x, slip_y, slip_z},
                          s.column(StepColumns::A) + first,
                          s.column(StepColumns::B) + first,
                          s.column(StepColumns::D_P) + first,
                          {cache[0], cache[1]},
                          {scratch[OUT_X], scratch[OUT_X + 1], scratch[OUT_X + 2]},
                          {scratch[WORK], scratch[WORK + 1], scratch[WORK + 2]}};
    drag_.law->forces(batch, gas_);
    const double *__restrict out_x = scratch[OUT_X], *__restrict out_y = scratch[OUT_X + 1],
                             *__restrict out_z = scratch[OUT_X + 2];
    const double *__restrict cache_0 = cache[0], *__restrict cache_1 = cache[1];
    for (int m = 0; m < n; ++m) {
      const std::size_t i = static_cast<std::size_t>(atoms[m]);
      const std::size_t c = first + m;
      double *row = rows + N_COLUMNS * i;
      double *fi = f + 3 * i;
      row[RE_CACHE] = cache_0[m];
      row[RE_CACHE + 1] = cache_1[m];
      // H = 1 (no correction) leaves every bit of the law's force as it is.
      const double drag[3] = {out_x[m] * h[c], out_y[m] * h[c], out_z[m] * h[c]};
      const double sum[3] = {(restart ? 0.0 : sum_x[c]) + drag[0], (restart ? 0.0 : sum_y[c]) + drag[1],
                             (restart ? 0.0 : sum_z[c]) + drag[2]};
      const double applied[3] = {drag[0] - vg_x[c], drag[1] - vg_y[c], drag[2] - vg_z[c]};
      sum_x[c] = sum[0];
      sum_y[c] = sum[1];
      sum_z[c] = sum[2];
      for (int k = 0; k < 3; ++k) {
        row[DRAG_X + k] = drag[k];
        row[DRAG_SUM_X + k] = sum[k];
        row[APPLIED_X + k] = applied[k];
        fi[k] += applied[k];
      }
    }
  }
}

}  // namespace liggfoam
