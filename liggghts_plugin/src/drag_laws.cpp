#include "drag_laws.h"

namespace liggfoam {

const std::vector<const DragLaw *> &drag_laws() {
  static const std::vector<const DragLaw *> laws = {&study_drag_law,     &wen_yu_drag_law,   &wen_yu_total_drag_law,
                                                    &gidaspow_drag_law,  &di_felice_drag_law, &beetstra_drag_law};
  return laws;
}

void DragLaw::forces(const DragBatch &batch, const GasProperties &gas) const {
  if (force_batch) {
    force_batch(batch, gas);
    return;
  }
  for (int i = 0; i < batch.n; ++i) {
    const double slip[3] = {batch.slip[0][i], batch.slip[1][i], batch.slip[2][i]};
    double cache[RE_CACHE_SIZE], out[3];
    for (int c = 0; c < RE_CACHE_SIZE; ++c) cache[c] = batch.cache[c][i];
    force(slip, DragFactors{batch.a[i], batch.b[i]}, batch.d_p[i], gas, cache, out);
    for (int c = 0; c < RE_CACHE_SIZE; ++c) batch.cache[c][i] = cache[c];
    for (int k = 0; k < 3; ++k) batch.out[k][i] = out[k];
  }
}

const DragLaw *find_drag_law(const std::string &name) {
  for (const DragLaw *law : drag_laws())
    if (name == law->name) return law;
  return nullptr;
}

}  // namespace liggfoam
