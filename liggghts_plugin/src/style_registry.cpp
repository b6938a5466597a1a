#include "style_registry.h"

#include "force.h"
#include "lammps.h"
#include "modify.h"
#include "pair.h"

#include "fix_couple_socket.h"
#include "fix_pcdd_drag.h"
#include "fix_riser_feed.h"
#include "fix_wall_vdw.h"
#include "pair_vdw_hamaker.h"
#include "private_access.h"

namespace liggfoam {

namespace {

template <typename PairStyle>
LAMMPS_NS::Pair *make_pair(LAMMPS_NS::LAMMPS *lmp) { return new PairStyle(lmp); }

template <typename FixStyle>
LAMMPS_NS::Fix *make_fix(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg) {
  return new FixStyle(lmp, narg, arg);
}

struct PairRegistration { const char *name; LAMMPS_NS::Force::PairCreator create; };
struct FixRegistration { const char *name; private_access::FixCreator create; };

// The one list of the toolkit's styles: add a style here and nowhere else.
const PairRegistration pair_styles[] = {
  {"vdw/hamaker", &make_pair<PairVdwHamaker>},
};
const FixRegistration fix_styles[] = {
  {"couple/socket", &make_fix<FixCoupleSocket>},
  {"pcdd/drag", &make_fix<FixPcddDrag>},
  {"riser/feed", &make_fix<FixRiserFeed>},
  {"wall/vdw", &make_fix<FixWallVdw>},
};

}  // namespace

const std::vector<StyleEntry> &toolkit_styles() {
  static const std::vector<StyleEntry> list = [] {
    std::vector<StyleEntry> out;
    for (const auto &p : pair_styles) out.push_back({"pair", p.name});
    for (const auto &f : fix_styles) out.push_back({"fix", f.name});
    return out;
  }();
  return list;
}

void register_styles(LAMMPS_NS::LAMMPS &lmp) {
  for (const auto &p : pair_styles) (*lmp.force->pair_map)[p.name] = p.create;
  auto &fixes = private_access::fix_map(*lmp.modify);
  for (const auto &f : fix_styles) fixes[f.name] = f.create;
}

void print_toolkit_styles(std::FILE *out) {
  std::fprintf(out, "* liggfoam styles (added by liggghts-pcdd to the stock ones above):\n");
  for (const auto &s : toolkit_styles())
    std::fprintf(out, "%-6s %s\n", s.kind.c_str(), s.name.c_str());
  std::fprintf(out, "\n");
}

}  // namespace liggfoam
