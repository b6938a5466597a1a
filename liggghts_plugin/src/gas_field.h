// The gas as the DEM side sees it: velocity, pressure gradient and cell
// porosity on the CFD grid (cell centres of a uniform nx x ny grid over
// [x0, x1] x [y0, y1]), bilinearly interpolated at particle positions.
// Uniform fields are the one-cell case. Filled from a file (standalone
// runs) or, by the coupling, from the socket.
#ifndef LIGGFOAM_GAS_FIELD_H
#define LIGGFOAM_GAS_FIELD_H

#include <string>
#include <vector>

#include "liggfoam/disc_area.h"

namespace liggfoam {

struct GasSample {
  double velocity[3];          // [m/s]
  double pressure_gradient[3]; // [Pa/m]
  double porosity;             // eps_3D of the cell holding the point (not interpolated)
};

class GasField {
 public:
  // A uniform field.
  GasField(const double velocity[3], const double pressure_gradient[3], double porosity);

  // Read a cell-field file; throws std::runtime_error naming the file, line and problem.
  // Format (whitespace separated, '#' starts a comment):
  //   grid nx ny x0 x1 y0 y1
  //   then nx*ny rows "ux uy dpdx dpdy eps", x index fastest (OpenFOAM's
  //   blockMesh cell order on the riser mesh).
  static GasField from_file(const std::string &path);

  // Velocity and pressure gradient bilinear in the cell-centre values,
  // constant beyond the outer centres; porosity of the cell holding (x, y).
  GasSample at(double x, double y) const;

 private:
  GasField() = default;
  UniformGrid grid_{1, 1, 0.0, 1.0, 0.0, 1.0};
  std::vector<double> centres_x_, centres_y_;  // interpolation nodes
  std::vector<double> nodal_;                  // ux uy dpdx dpdy per cell, index i + nx j
  std::vector<double> porosity_;               // per cell
};

}  // namespace liggfoam

#endif
