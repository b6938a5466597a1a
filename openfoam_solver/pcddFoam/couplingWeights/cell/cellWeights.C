#include "cellWeights.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
    defineTypeNameAndDebug(cellWeights, 0);
    addToRunTimeSelectionTable(couplingWeights, cellWeights, grid);
}


Foam::cellWeights::cellWeights(const liggfoam::UniformGrid& grid)
:
    couplingWeights(grid)
{}


void Foam::cellWeights::stencil(double x, double y, label* cells, double* weights) const
{
    cells[0] = grid_.cell_of(x, y);
    weights[0] = 1.0;
    for (int k = 1; k < kStencil; ++k)
    {
        cells[k] = 0;
        weights[k] = 0.0;
    }
}
