#include "gas_field.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace liggfoam {

GasField::GasField(const double velocity[3], const double pressure_gradient[3], double porosity) {
  GasSample s{};
  for (int k = 0; k < 3; ++k) {
    s.velocity[k] = velocity[k];
    s.pressure_gradient[k] = pressure_gradient[k];
  }
  s.porosity = porosity;
  cells_.assign(1, s);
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
      if (!(words >> field.nx_ >> field.ny_ >> field.x0_ >> field.x1_ >> field.y0_ >> field.y1_))
        fail("grid needs nx ny x0 x1 y0 y1");
      if (field.nx_ < 1 || field.ny_ < 1 || !(field.x1_ > field.x0_) || !(field.y1_ > field.y0_))
        fail("grid sizes must be >= 1 and the extents increasing");
      field.cells_.reserve(static_cast<size_t>(field.nx_) * field.ny_);
      have_grid = true;
      continue;
    }
    GasSample s{};
    std::istringstream row(line);
    if (!(row >> s.velocity[0] >> s.velocity[1] >> s.pressure_gradient[0] >>
          s.pressure_gradient[1] >> s.porosity))
      fail("expected 'ux uy dpdx dpdy eps'");
    if (!(s.porosity > 0.0 && s.porosity <= 1.0)) fail("porosity must lie in (0, 1]");
    field.cells_.push_back(s);
  }
  if (!have_grid) fail("no grid line");
  const size_t want = static_cast<size_t>(field.nx_) * field.ny_;
  if (field.cells_.size() != want)
    throw std::runtime_error(path + ": " + std::to_string(field.cells_.size()) + " cell rows, grid needs " +
                             std::to_string(want));
  return field;
}

GasSample GasField::at(double x, double y) const {
  if (cells_.size() == 1) return cells_[0];
  // Position in cell-centre index space, clamped to the outer centres.
  const double fx = std::clamp((x - x0_) / (x1_ - x0_) * nx_ - 0.5, 0.0, nx_ - 1.0);
  const double fy = std::clamp((y - y0_) / (y1_ - y0_) * ny_ - 0.5, 0.0, ny_ - 1.0);
  const int i0 = std::min(static_cast<int>(fx), std::max(nx_ - 2, 0));
  const int j0 = std::min(static_cast<int>(fy), std::max(ny_ - 2, 0));
  const int i1 = std::min(i0 + 1, nx_ - 1), j1 = std::min(j0 + 1, ny_ - 1);
  const double tx = fx - i0, ty = fy - j0;
  const double w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
  const GasSample &a = cells_[i0 + nx_ * j0], &b = cells_[i1 + nx_ * j0];
  const GasSample &c = cells_[i0 + nx_ * j1], &d = cells_[i1 + nx_ * j1];
  GasSample s{};
  for (int k = 0; k < 3; ++k) {
    s.velocity[k] = w00 * a.velocity[k] + w10 * b.velocity[k] + w01 * c.velocity[k] + w11 * d.velocity[k];
    s.pressure_gradient[k] = w00 * a.pressure_gradient[k] + w10 * b.pressure_gradient[k] +
                             w01 * c.pressure_gradient[k] + w11 * d.pressure_gradient[k];
  }
  const int ci = std::clamp(static_cast<int>(std::floor((x - x0_) / (x1_ - x0_) * nx_)), 0, nx_ - 1);
  const int cj = std::clamp(static_cast<int>(std::floor((y - y0_) / (y1_ - y0_) * ny_)), 0, ny_ - 1);
  s.porosity = cells_[ci + nx_ * cj].porosity;
  return s;
}

}  // namespace liggfoam
