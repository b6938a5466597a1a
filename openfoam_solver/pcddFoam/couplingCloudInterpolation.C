/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    couplingCloud: The gas at the particles, with the weights of the source, and the
    whole-grid fields it is read from.

\*---------------------------------------------------------------------------*/

#include "couplingCloud.H"

#include "liggfoam/tensor_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

std::vector<double> Foam::couplingCloud::globalPorosity(const volScalarField& eps) const
{
    scalarField global(grid_.nx*grid_.ny, 0.0);
    forAll(eps, celli)
    {
        global[globalCell_[celli]] = eps[celli];
    }
    Pstream::listCombineGather(global, plusEqOp<scalar>());
    Pstream::listCombineScatter(global);
    return std::vector<double>(global.begin(), global.end());
}


void Foam::couplingCloud::interpolate
(
    const volVectorField& U,
    const volVectorField& gradP,
    const volScalarField& eps,
    double* Up,
    double* gradPp,
    double* epsCell,
    double* epsField
) const
{
    const std::vector<double> porosity = globalPorosity(eps);
    const size_t n = x_.size();
    // The transpose of setSource: the same cells, the same weights.
    const vectorField uCells(globalCells(U)), gCells(globalCells(gradP));
    for (size_t p = 0; p < n; ++p)
    {
        const vector u(atParticle<vector>(p, uCells)), g(atParticle<vector>(p, gCells));
        const scalar e = atParticle<scalar>(p, porosity);
        for (direction c = 0; c < 3; ++c)
        {
            Up[3*p + c] = u[c];
            gradPp[3*p + c] = g[c];
        }
        epsCell[p] = e;
    }
    if (epsField) std::copy(porosity.begin(), porosity.end(), epsField);
}


Foam::vectorField Foam::couplingCloud::globalCells(const volVectorField& field) const
{
    vectorField global(grid_.nx*grid_.ny, Zero);
    forAll(field, celli)
    {
        global[globalCell_[celli]] = field[celli];
    }
    if (Pstream::parRun())
    {
        Pstream::listCombineGather(global, plusEqOp<vector>());
        Pstream::listCombineScatter(global);
    }
    return global;
}


void Foam::couplingCloud::writeParticleGas
(
    const fileName& path,
    const volVectorField& U,
    const volVectorField& gradP,
    const volScalarField& eps
) const
{
    std::vector<double> Up(3*x_.size()), gradPp(3*x_.size()), epsCell(x_.size());
    interpolate(U, gradP, eps, Up.data(), gradPp.data(), epsCell.data());
    if (!Pstream::master()) return;
    std::ofstream out(path);
    out.precision(17);
    out << "# gas at the particles: x y Ux Uy Uz dpdx dpdy dpdz [Pa/m] epsCell\n";
    for (size_t p = 0; p < x_.size(); ++p)
    {
        out << x_[p] << ' ' << y_[p];
        for (int c = 0; c < 3; ++c) out << ' ' << Up[3*p + c];
        for (int c = 0; c < 3; ++c) out << ' ' << gradPp[3*p + c];
        out << ' ' << epsCell[p] << '\n';
    }
}


// ************************************************************************* //
