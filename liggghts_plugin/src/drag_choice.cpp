#include "drag_choice.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace liggfoam {

namespace {

std::string join(const std::vector<std::string> &names) {
  std::string out;
  for (const auto &n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

template <class Records>
std::string names_of(const Records &records) {
  std::vector<std::string> out;
  for (const auto *r : records) out.push_back(r->name);
  return join(out);
}

bool parse_number(const char *text, double &value) {
  char *end = nullptr;
  value = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(value);
}

}  // namespace

const std::vector<DragAlias> &drag_aliases() {
  static const std::vector<DragAlias> aliases = {
      {"pcdd", &study_drag_law, DragPorosity::pcdd},
      {"pcdd-wenyu", &wen_yu_total_drag_law, DragPorosity::pcdd},
      {"wenyu-cell", &wen_yu_total_drag_law, DragPorosity::cell},
      {"gidaspow-cell", &gidaspow_drag_law, DragPorosity::cell},
  };
  return aliases;
}

const std::vector<std::string> &drag_porosity_names() {
  static const std::vector<std::string> names = {porosity_name(DragPorosity::pcdd), porosity_name(DragPorosity::cell)};
  return names;
}

const char *porosity_name(DragPorosity porosity) { return porosity == DragPorosity::pcdd ? "pcdd" : "cell"; }

std::string DragChoice::describe() const {
  std::ostringstream out;
  out.precision(17);
  out << "law " << law->name << " porosity " << porosity_name(porosity) << " correction " << correction->name;
  for (std::size_t k = 0; k < correction->parameters.size() && k < parameters.size(); ++k)
    out << ' ' << correction->parameters[k] << ' ' << parameters[k];
  return out.str();
}

int parse_drag_keyword(int narg, char **arg, int iarg, DragChoice &choice, std::string &problem) {
  const std::string key = arg[iarg];
  if (key != "model" && key != "law" && key != "porosity" && key != "correction") return iarg;
  if (iarg + 1 >= narg) {
    problem = "keyword '" + key + "' needs a value";
    return narg;
  }
  const std::string value = arg[iarg + 1];
  if (key == "model") {
    for (const DragAlias &alias : drag_aliases())
      if (value == alias.name) {
        choice.law = alias.law;
        choice.porosity = alias.porosity;
        choice.correction = &no_drag_correction;
        choice.parameters.clear();
        return iarg + 2;
      }
    std::vector<std::string> names;
    for (const DragAlias &alias : drag_aliases()) names.push_back(alias.name);
    problem = "unknown model '" + value + "' (known: " + join(names) + "; or law, porosity, correction)";
    return narg;
  }
  if (key == "law") {
    choice.law = find_drag_law(value);
    if (!choice.law) problem = "unknown law '" + value + "' (known: " + names_of(drag_laws()) + ")";
    return choice.law ? iarg + 2 : narg;
  }
  if (key == "porosity") {
    for (DragPorosity source : {DragPorosity::pcdd, DragPorosity::cell})
      if (value == porosity_name(source)) {
        choice.porosity = source;
        return iarg + 2;
      }
    problem = "porosity must be " + join(drag_porosity_names()) + ", got '" + value + "'";
    return narg;
  }
  const DragCorrection *correction = find_drag_correction(value);
  if (!correction) {
    problem = "unknown correction '" + value + "' (known: " + names_of(drag_corrections()) + ")";
    return narg;
  }
  choice.correction = correction;
  choice.parameters.assign(correction->parameters.size(), NAN);
  iarg += 2;
  // Its parameters, as name-value pairs in any order.
  for (bool more = true; more && iarg < narg;) {
    more = false;
    for (std::size_t k = 0; k < correction->parameters.size(); ++k) {
      if (correction->parameters[k] != arg[iarg]) continue;
      if (iarg + 1 >= narg || !parse_number(arg[iarg + 1], choice.parameters[k])) {
        problem = "correction " + value + ": " + correction->parameters[k] + " needs a number";
        return narg;
      }
      iarg += 2;
      more = true;
      break;
    }
  }
  return iarg;
}

std::string check_drag_choice(const DragChoice &choice) {
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < choice.correction->parameters.size(); ++k)
    if (k >= choice.parameters.size() || std::isnan(choice.parameters[k]))
      missing.push_back(choice.correction->parameters[k]);
  if (!missing.empty())
    return std::string("correction ") + choice.correction->name + " needs " + join(missing);
  return "";
}

}  // namespace liggfoam
