#include "drag_laws.h"

namespace liggfoam {

const std::vector<const DragLaw *> &drag_laws() {
  static const std::vector<const DragLaw *> laws = {&study_drag_law,     &wen_yu_drag_law,   &wen_yu_total_drag_law,
                                                    &gidaspow_drag_law,  &di_felice_drag_law, &beetstra_drag_law};
  return laws;
}

const DragLaw *find_drag_law(const std::string &name) {
  for (const DragLaw *law : drag_laws())
    if (name == law->name) return law;
  return nullptr;
}

}  // namespace liggfoam
