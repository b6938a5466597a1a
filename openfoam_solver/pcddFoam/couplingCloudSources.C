/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    couplingCloud: What the particles give the gas, cell by cell: the stencils of the coupling
    weights, the PAF voidage, the continuity equation's d(eps)/dt, the
    momentum source and its implicit part.

\*---------------------------------------------------------------------------*/

#include "couplingCloud.H"

#include "liggfoam/tensor_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::couplingCloud::setStencils()
{
    // The cells each particle exchanges with and their weights, once per
    // exchange: the source and the gas at the particle use the same ones.
    const size_t n = x_.size();
    stencilCell_.assign(kStencil*n, 0);
    stencilWeight_.assign(kStencil*n, 0.0);
    for (size_t p = 0; p < n; ++p)
    {
        weights_->stencil(x_[p], y_[p], &stencilCell_[kStencil*p], &stencilWeight_[kStencil*p]);
    }
}


void Foam::couplingCloud::setVoidage(volScalarField& eps2D, volScalarField& eps) const
{
    std::vector<double> solid(grid_.nx*grid_.ny, 0.0);
    const bool ramps = haveIds_ && rampSteps_ > 0 && age_.size() == x_.size();
    for (size_t p = 0; p < x_.size(); ++p)
    {
        const scalar weight = ramps ? rampIn(age_[p]) : 1.0;
        if (weight > 0) liggfoam::add_disc(grid_, x_[p], y_[p], radius_[p], solid, weight);
    }
    for (size_t k = 0; k < fadingAge_.size(); ++k)
    {
        liggfoam::add_disc
        (
            grid_, fading_[3*k], fading_[3*k + 1], fading_[3*k + 2], solid,
            rampIn(rampSteps_ - fadingAge_[k])
        );
    }
    scalarField& e2 = eps2D.primitiveFieldRef();
    scalarField& e3 = eps.primitiveFieldRef();
    forAll(e2, celli)
    {
        e2[celli] = 1.0 - solid[globalCell_[celli]];
        e3[celli] = liggfoam::eps3d_from_eps2d(e2[celli], epsMin_);
    }
    eps2D.correctBoundaryConditions();
    eps.correctBoundaryConditions();
}


Foam::scalar Foam::couplingCloud::setVolumeRate
(
    const volScalarField& eps2D,
    const volScalarField& eps,
    volScalarField& rate
) const
{
    // The 2D-to-3D mapping is not linear in the solid area, so particles
    // that only move (none in, none out) change sum (1 - eps) V: a disc
    // going from a dense cell to a dilute one frees more gas volume in the
    // first than it takes in the second. Incompressible, the gas pushes that
    // volume through the outlet within the step (the outlet flux swings by
    // tens of per cent of the inlet's in the study's riser). Conserving, a
    // cell's rate is its change of solid area fraction times the riser's
    // mapped solid per area fraction: local, linear in the discs (a moving
    // disc's two changes cancel), and in the mapped measure overall.
    rate = fvc::ddt(eps);
    if (!conservingVolume_) return 0;
    const scalarField& V = mesh_.V();
    const scalarField& e2 = eps2D.primitiveField();
    const scalarField& e2Old = eps2D.oldTime().primitiveField();
    const scalar linear = gSum((2.0 - e2 - e2Old)*V);
    if (linear <= 0) return 0;
    const scalar mappedPerLinear =
        gSum((2.0 - eps.primitiveField() - eps.oldTime().primitiveField())*V)/linear;
    const scalar mappedRate = gSum(rate.primitiveField()*V);
    rate = mappedPerLinear*fvc::ddt(eps2D);
    return mappedRate - gSum(rate.primitiveField()*V);
}


void Foam::couplingCloud::setSource(volVectorField& Fp) const
{
    vectorField global(grid_.nx*grid_.ny, Zero);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        addToCells(p, vector(force_[3*p], force_[3*p + 1], force_[3*p + 2]), global);
    }
    vectorField& f = Fp.primitiveFieldRef();
    forAll(f, celli)
    {
        f[celli] = global[globalCell_[celli]];
    }
    Fp.correctBoundaryConditions();
}


void Foam::couplingCloud::setDragCoefficient(volScalarField& K, const volVectorField& U) const
{
    // The gas then feels -Fp - K (U - U^n): the momentum of the explicit
    // scheme once an exchange has converged, but stable however dense a
    // cell is (the explicit one needs dt K / (rho_g eps) below about 1).
    const vectorField uCells(globalCells(U));
    scalarField global(grid_.nx*grid_.ny, 0.0);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        const vector slip
        (
            atParticle<vector>(p, uCells) - vector(velocity_[3*p], velocity_[3*p + 1], velocity_[3*p + 2])
        );
        const vector f(force_[3*p], force_[3*p + 1], force_[3*p + 2]);
        const scalar slip2 = magSqr(slip);
        const scalar beta = slip2 > VSMALL ? max(f & slip, scalar(0))/slip2 : 0;
        if (beta != 0) addToCells(p, beta, global);
    }
    scalarField& k = K.primitiveFieldRef();
    forAll(k, celli)
    {
        k[celli] = global[globalCell_[celli]];
    }
    K.correctBoundaryConditions();
}


Foam::vector Foam::couplingCloud::totalForce() const
{
    vector sum(Zero);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        sum += vector(force_[3*p], force_[3*p + 1], force_[3*p + 2]);
    }
    return sum;
}


// ************************************************************************* //
