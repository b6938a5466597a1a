#include "gas_field.h"

#include "liggfoam/tensor_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace liggfoam {

GasField::GasField(const double velocity[3], const double pressure_gradient[3], double porosity) {
  centres_x_ = {0.5};
  centres_y_ = {0.5};
  nodal_ = {velocity[0], velocity[1], pressure_gradient[0], pressure_gradient[1]};
  porosity_ = {porosity};
}

GasField GasField::from_file(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open gas field file " + path);
  GasField field;
  std::string line;
  int lineno = 0;
  bool have_grid = false;
  auto fail = [&](const std::string &what) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string first;
    if (!(words >> first)) continue;
    if (!have_grid) {
      if (first != "grid") fail("expected 'grid nx ny x0 x1 y0 y1' first");
      UniformGrid &g = field.grid_;
      if (!(words >> g.nx >> g.ny >> g.x0 >> g.x1 >> g.y0 >> g.y1)) fail("grid needs nx ny x0 x1 y0 y1");
      if (g.nx < 1 || g.ny < 1 || !(g.x1 > g.x0) || !(g.y1 > g.y0))
        fail("grid sizes must be >= 1 and the extents increasing");
      for (int i = 0; i < g.nx; ++i) field.centres_x_.push_back(g.x0 + (i + 0.5) * g.dx());
      for (int j = 0; j < g.ny; ++j) field.centres_y_.push_back(g.y0 + (j + 0.5) * g.dy());
      have_grid = true;
      continue;
    }
    double ux, uy, gx, gy, eps;
    std::istringstream row(line);
    if (!(row >> ux >> uy >> gx >> gy >> eps)) fail("expected 'ux uy dpdx dpdy eps'");
    if (!(eps > 0.0 && eps <= 1.0)) fail("porosity must lie in (0, 1]");
    field.nodal_.insert(field.nodal_.end(), {ux, uy, gx, gy});
    field.porosity_.push_back(eps);
  }
  if (!have_grid) fail("no grid line");
  const size_t want = static_cast<size_t>(field.grid_.nx) * field.grid_.ny;
  if (field.porosity_.size() != want)
    throw std::runtime_error(path + ": " + std::to_string(field.porosity_.size()) + " cell rows, grid needs " +
                             std::to_string(want));
  return field;
}

GasSample GasField::at(double x, double y) const {
  double v[4];
  interpolate(centres_x_, centres_y_, nodal_, 4, x, y, v);
  GasSample s{};
  s.velocity[0] = v[0];
  s.velocity[1] = v[1];
  s.pressure_gradient[0] = v[2];
  s.pressure_gradient[1] = v[3];
  s.porosity = porosity_.size() == 1 ? porosity_[0] : porosity_[grid_.cell_of(x, y)];
  return s;
}

}  // namespace liggfoam
