#include "bilinearWeights.H"
#include "addToRunTimeSelectionTable.H"
#include "liggfoam/tensor_grid.h"

namespace Foam
{
    defineTypeNameAndDebug(bilinearWeights, 0);
    addToRunTimeSelectionTable(couplingWeights, bilinearWeights, grid);
}


Foam::bilinearWeights::bilinearWeights(const liggfoam::UniformGrid& grid)
:
    couplingWeights(grid),
    xs_(grid.nx),
    ys_(grid.ny + 2*(grid.periodic_y ? 1 : 0)),
    extraRows_(grid.periodic_y ? 1 : 0)
{
    for (label i = 0; i < grid_.nx; ++i) xs_[i] = grid_.x0 + (i + 0.5)*grid_.dx();
    for (label j = 0; j < label(ys_.size()); ++j) ys_[j] = grid_.y0 + (j - extraRows_ + 0.5)*grid_.dy();
}


void Foam::bilinearWeights::stencil(double x, double y, label* cells, double* weights) const
{
    const liggfoam::BilinearWeights w = liggfoam::bilinear_weights(xs_, ys_, x, grid_.wrapped_y(y));
    auto row = [this](label j) { return (j - extraRows_ + grid_.ny) % grid_.ny; };
    const label j0 = row(w.j0), j1 = row(w.j1);
    cells[0] = w.i0 + grid_.nx*j0;
    cells[1] = w.i1 + grid_.nx*j0;
    cells[2] = w.i0 + grid_.nx*j1;
    cells[3] = w.i1 + grid_.nx*j1;
    weights[0] = w.w00;
    weights[1] = w.w10;
    weights[2] = w.w01;
    weights[3] = w.w11;
}
