// Whether the two codes' clocks name the same DEM step at an exchange.
//
// LIGGGHTS's time is atime + (step - atimestep) * dt: exact up to one
// product. The gas time is OpenFOAM's sum of its CFD steps (Time::operator++
// adds deltaT to the value), whose round-off grows with the number of steps
// (about 2e-12 s by t = 0.59 s on case 1's 2e-6 s step, 3e5 exchanges), and
// a resumed gas run starts from the value its time folder's name holds. An
// absolute tolerance near round-off therefore stops a long run part way; a
// share of the DEM step does not, and still catches a clock one DEM step off.
#pragma once

#include <cmath>

namespace liggfoam {

// The largest difference of the clocks, as a share of the DEM step.
constexpr double clock_tolerance_share = 0.01;

inline bool same_dem_step(double dem_time, double gas_time, double dem_dt) {
  return std::fabs(dem_time - gas_time) <= clock_tolerance_share * dem_dt;
}

}  // namespace liggfoam
