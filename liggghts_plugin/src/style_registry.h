// The toolkit's LIGGGHTS styles, and their registration into a LAMMPS
// instance built over Debian's libliggghts.
#ifndef LIGGFOAM_STYLE_REGISTRY_H
#define LIGGFOAM_STYLE_REGISTRY_H

#include <cstdio>
#include <string>
#include <vector>

namespace LAMMPS_NS { class LAMMPS; }

namespace liggfoam {

struct StyleEntry {
  std::string kind;  // "pair" or "fix"
  std::string name;  // the style name used in input scripts
};

// Every style this executable adds to the stock ones.
const std::vector<StyleEntry> &toolkit_styles();

// Add the toolkit's creators to lmp's pair and fix maps; call once, after
// the LAMMPS constructor and before the input script is read.
void register_styles(LAMMPS_NS::LAMMPS &lmp);

// The "-h" section that lists the toolkit's styles (after the stock list).
void print_toolkit_styles(std::FILE *out);

}  // namespace liggfoam

#endif
