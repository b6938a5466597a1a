// Evaluates the plugin's drag laws (src/drag_models.cpp) on rows read from
// standard input, for tests/test_drag_laws.py to compare with the shared
// vectors:
//   input:  model d_p rho_g mu_g ux uy uz vx vy vz eps     (one state per line)
//   output: Fx Fy Fz                                       (%.17g)
// With --cache, every law keeps one Re^p cache over the lines (as a particle
// does over DEM steps), so that a sequence of nearby states exercises it.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "drag_models.h"

int main(int argc, char **argv) {
  const bool cached = argc > 1 && std::strcmp(argv[1], "--cache") == 0;
  std::map<std::string, std::vector<double>> caches;
  std::string line;
  int lineno = 0;
  while (std::getline(std::cin, line)) {
    ++lineno;
    std::istringstream in(line);
    std::string model;
    double d_p, rho, mu, u[3], v[3], eps;
    if (!(in >> model >> d_p >> rho >> mu >> u[0] >> u[1] >> u[2] >> v[0] >> v[1] >> v[2] >> eps)) {
      std::fprintf(stderr, "line %d: expected 'model d_p rho_g mu_g ux uy uz vx vy vz eps'\n", lineno);
      return 2;
    }
    const liggfoam::DragLaw *law = liggfoam::find_drag_law(model);
    if (!law) {
      std::fprintf(stderr, "line %d: unknown drag model '%s'\n", lineno, model.c_str());
      return 2;
    }
    const double slip[3] = {u[0] - v[0], u[1] - v[1], u[2] - v[2]};
    double force[3];
    double *cache = nullptr;
    if (cached) {
      auto &c = caches[model];
      c.resize(liggfoam::RE_CACHE_SIZE, 0.0);
      cache = c.data();
    }
    law->evaluate(slip, eps, d_p, liggfoam::GasProperties{rho, mu}, force, cache);
    std::printf("%.17g %.17g %.17g\n", force[0], force[1], force[2]);
  }
  return 0;
}
