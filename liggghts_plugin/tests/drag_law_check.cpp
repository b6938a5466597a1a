// Evaluates the plugin's drag family (src/drag_*.cpp) on rows read from
// standard input, for the tests to compare with the reference kernels:
//   input:  CHOICE d_p rho_g mu_g ux uy uz vx vy vz eps     (one state per line)
//   output: Fx Fy Fz H                                      (%.17g; H the correction's factor)
// CHOICE is an older name (pcdd, wenyu-cell, ...) or LAW[/CORRECTION[:NAME=VALUE,...]],
// e.g. wen-yu/emms or study/constant:factor=0.5.
// With --cache, every choice keeps one Re^p cache over the lines (as a
// particle does over DEM steps), so that a sequence of nearby states exercises it.
// With --cache --particles P, line l of a choice is particle l mod P, each
// with its own cache; with --batch P the same, every P consecutive lines of
// a choice one DEM step through the law's batch loop (DragLaw::forces), so
// that a test can compare the two paths bit for bit.
// With --list, it prints the family's records instead (one per line):
//   law NAME NEEDS... | porosity NAME | correction NAME PARAMETER... | alias NAME LAW POROSITY
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "drag_choice.h"

namespace {

void list_family() {
  for (const liggfoam::DragLaw *law : liggfoam::drag_laws()) std::printf("law %s %s\n", law->name, law->needs);
  for (const std::string &name : liggfoam::drag_porosity_names()) std::printf("porosity %s\n", name.c_str());
  for (const liggfoam::DragCorrection *c : liggfoam::drag_corrections()) {
    std::printf("correction %s", c->name);
    for (const std::string &p : c->parameters) std::printf(" %s", p.c_str());
    std::printf("\n");
  }
  for (const liggfoam::DragAlias &a : liggfoam::drag_aliases())
    std::printf("alias %s %s %s\n", a.name, a.law->name, liggfoam::porosity_name(a.porosity));
}

// The choice a CHOICE token names, through the fix's own keyword parser.
std::string parse_choice(const std::string &token, liggfoam::DragChoice &choice) {
  std::vector<std::string> words;
  const std::size_t slash = token.find('/');
  if (slash == std::string::npos && liggfoam::find_drag_law(token) == nullptr) {
    words = {"model", token};
  } else {
    words = {"law", token.substr(0, slash)};
    if (slash != std::string::npos) {
      const std::string rest = token.substr(slash + 1);
      const std::size_t colon = rest.find(':');
      words.insert(words.end(), {"correction", rest.substr(0, colon)});
      std::istringstream pairs(colon == std::string::npos ? "" : rest.substr(colon + 1));
      for (std::string pair; std::getline(pairs, pair, ',');) {
        const std::size_t eq = pair.find('=');
        words.insert(words.end(), {pair.substr(0, eq), eq == std::string::npos ? "" : pair.substr(eq + 1)});
      }
    }
  }
  std::vector<char *> args;
  for (auto &w : words) args.push_back(&w[0]);
  std::string problem;
  for (int i = 0; i < static_cast<int>(args.size()) && problem.empty();) {
    const int next = liggfoam::parse_drag_keyword(static_cast<int>(args.size()), args.data(), i, choice, problem);
    if (problem.empty() && next == i) problem = "unexpected '" + words[i] + "'";
    i = next;
  }
  return problem.empty() ? liggfoam::check_drag_choice(choice) : problem;
}

struct State {
  liggfoam::DragChoice choice;
  std::vector<double> caches;  // RE_CACHE_SIZE per particle
  long lines = 0;
  // --batch: the step being gathered (columns) and its output rows.
  std::vector<double> slip[3], a, b, d_p, eps;
};

void print_force(const double force[3], double h) {
  std::printf("%.17g %.17g %.17g %.17g\n", force[0], force[1], force[2], h);
}

// One step of a choice's particles through the batch loop, the law's
// factors as fix pcdd/drag prepares them; prints a line per particle.
void run_batch(State &st, const liggfoam::GasProperties &gas) {
  const int n = static_cast<int>(st.a.size());
  std::vector<double> cache[liggfoam::RE_CACHE_SIZE], out[3], work[3];
  for (int c = 0; c < liggfoam::RE_CACHE_SIZE; ++c) {
    cache[c].resize(n);
    for (int m = 0; m < n; ++m) cache[c][m] = st.caches[liggfoam::RE_CACHE_SIZE * m + c];
  }
  for (int k = 0; k < 3; ++k) out[k].resize(n), work[k].resize(n);
  const liggfoam::DragBatch batch{n, {st.slip[0].data(), st.slip[1].data(), st.slip[2].data()},
                                  st.a.data(), st.b.data(), st.d_p.data(), {cache[0].data(), cache[1].data()},
                                  {out[0].data(), out[1].data(), out[2].data()},
                                  {work[0].data(), work[1].data(), work[2].data()}};
  st.choice.law->forces(batch, gas);
  for (int m = 0; m < n; ++m) {
    for (int c = 0; c < liggfoam::RE_CACHE_SIZE; ++c) st.caches[liggfoam::RE_CACHE_SIZE * m + c] = cache[c][m];
    const double h = st.choice.correction_factor(st.eps[m]);
    double force[3];
    for (int k = 0; k < 3; ++k) force[k] = out[k][m] * h;
    print_force(force, h);
  }
  for (auto *column : {&st.slip[0], &st.slip[1], &st.slip[2], &st.a, &st.b, &st.d_p, &st.eps}) column->clear();
}

}  // namespace

int main(int argc, char **argv) {
  if (argc > 1 && std::strcmp(argv[1], "--list") == 0) {
    list_family();
    return 0;
  }
  bool cached = false;
  int particles = 1, batch = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--cache") cached = true;
    else if ((flag == "--particles" || flag == "--batch") && i + 1 < argc)
      (flag == "--batch" ? batch : particles) = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "unknown argument '%s' (known: --list, --cache, --particles P, --batch P)\n", argv[i]);
      return 2;
    }
  }
  if (batch > 0) cached = true, particles = batch;
  if (particles < 1) {
    std::fprintf(stderr, "--particles and --batch need a count >= 1\n");
    return 2;
  }
  std::map<std::string, State> states;
  std::string line;
  int lineno = 0;
  liggfoam::GasProperties gas{0.0, 0.0};
  while (std::getline(std::cin, line)) {
    ++lineno;
    std::istringstream in(line);
    std::string token;
    double d_p, rho, mu, u[3], v[3], eps;
    if (!(in >> token >> d_p >> rho >> mu >> u[0] >> u[1] >> u[2] >> v[0] >> v[1] >> v[2] >> eps)) {
      std::fprintf(stderr, "line %d: expected 'choice d_p rho_g mu_g ux uy uz vx vy vz eps'\n", lineno);
      return 2;
    }
    if (!states.count(token)) {
      State st;
      const std::string problem = parse_choice(token, st.choice);
      if (!problem.empty()) {
        std::fprintf(stderr, "line %d: %s\n", lineno, problem.c_str());
        return 2;
      }
      st.caches.assign(static_cast<std::size_t>(liggfoam::RE_CACHE_SIZE) * particles, 0.0);
      states[token] = st;
    }
    State &st = states[token];
    gas = liggfoam::GasProperties{rho, mu};
    const double slip[3] = {u[0] - v[0], u[1] - v[1], u[2] - v[2]};
    if (batch > 0) {
      const liggfoam::DragFactors factors = st.choice.law->prepare(eps);
      for (int k = 0; k < 3; ++k) st.slip[k].push_back(slip[k]);
      st.a.push_back(factors.a);
      st.b.push_back(factors.b);
      st.d_p.push_back(d_p);
      st.eps.push_back(eps);
      if (static_cast<int>(st.a.size()) == batch) run_batch(st, gas);
      continue;
    }
    double force[3];
    double *cache = cached ? &st.caches[liggfoam::RE_CACHE_SIZE * (st.lines++ % particles)] : nullptr;
    // As fix pcdd/drag does: the law's force times the correction's factor.
    st.choice.law->evaluate(slip, eps, d_p, gas, force, cache);
    const double h = st.choice.correction_factor(eps);
    for (double &f : force) f *= h;
    print_force(force, h);
  }
  for (auto &entry : states)
    if (!entry.second.a.empty()) run_batch(entry.second, gas);  // a last, partial step
  return 0;
}
