/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::couplingWeights

Description
    The cells a particle exchanges momentum with and their weights w_pc:
    the gas a particle feels (velocity, pressure gradient, porosity) is
    sum_c w_pc phi_c, and its reaction goes into the same cells with the
    same weights, so that momentum and the power of the drag balance cell
    by cell (physics.md 3.3). A small family selected by name
    (couplingWeights in constant/couplingProperties); each member is a
    class of its own in couplingWeights/NAME/, registered in the run-time
    selection table:

    - cell: the particle's own cell, weight 1;
    - bilinear: the four cell centres around it, bilinear weights
      (constant beyond the outermost centres; a periodic riser wraps).

    Adding a member: a class derived from this one with TypeName("NAME")
    and stencil(), addToRunTimeSelectionTable in its .C, the .C in
    Make/files, its reference kernel in liggfoam.models.kernels and a test.

\*---------------------------------------------------------------------------*/

#ifndef couplingWeights_H
#define couplingWeights_H

#include "autoPtr.H"
#include "runTimeSelectionTables.H"
#include "typeInfo.H"

#include "liggfoam/disc_area.h"

namespace Foam
{

class couplingWeights
{
protected:

    const liggfoam::UniformGrid grid_;

public:

    //- The most cells a particle exchanges with
    static constexpr int kStencil = 4;

    TypeName("couplingWeights");

    declareRunTimeSelectionTable
    (
        autoPtr,
        couplingWeights,
        grid,
        (const liggfoam::UniformGrid& grid),
        (grid)
    );

    explicit couplingWeights(const liggfoam::UniformGrid& grid);

    //- The member named `name` (a fatal error listing the members if none)
    static autoPtr<couplingWeights> New(const word& name, const liggfoam::UniformGrid& grid);

    virtual ~couplingWeights() = default;

    //- The cells (grid index i + nx j) and weights of a particle at (x, y):
    //  kStencil of each, the unused ones with weight 0
    virtual void stencil(double x, double y, label* cells, double* weights) const = 0;
};

}

#endif
