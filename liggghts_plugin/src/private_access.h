// Access to two private members of libliggghts' classes, without patching
// LIGGGHTS: Modify::fix_map (fix styles are looked up there, and only the
// constructor fills it) and LAMMPS::help() (the stock "-h" listing).
//
// The standard allows naming a private member in an explicit template
// instantiation ([temp.explicit]/12: access checking does not apply to the
// names in it). A class template instantiated with the member pointer
// defines a friend function that returns it; that function is then the
// only way in. Used in style_registry.cpp and nowhere else.
#ifndef LIGGFOAM_PRIVATE_ACCESS_H
#define LIGGFOAM_PRIVATE_ACCESS_H

#include <map>
#include <string>

#include "lammps.h"
#include "modify.h"

namespace liggfoam {
namespace private_access {

// Type of Modify::fix_map, spelled out because its typedef is private too.
using FixCreator = LAMMPS_NS::Fix *(*)(LAMMPS_NS::LAMMPS *, int, char **);
using FixMap = std::map<std::string, FixCreator>;

struct ModifyFixMap { using type = FixMap *LAMMPS_NS::Modify::*; };
struct LammpsHelp { using type = void (LAMMPS_NS::LAMMPS::*)(); };

template <typename Tag, typename Tag::type Member>
struct Grant {
  friend typename Tag::type member(Tag) { return Member; }
};

typename ModifyFixMap::type member(ModifyFixMap);
typename LammpsHelp::type member(LammpsHelp);

template struct Grant<ModifyFixMap, &LAMMPS_NS::Modify::fix_map>;
template struct Grant<LammpsHelp, &LAMMPS_NS::LAMMPS::help>;

inline FixMap &fix_map(LAMMPS_NS::Modify &modify) { return *(modify.*member(ModifyFixMap{})); }
inline void print_stock_help(LAMMPS_NS::LAMMPS &lmp) { (lmp.*member(LammpsHelp{}))(); }

}  // namespace private_access
}  // namespace liggfoam

#endif
