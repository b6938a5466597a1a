/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::cellWeights

Description
    couplingWeights cell (the default): a particle exchanges with its own
    cell only, weight 1, both ways: the reading closest to a solver on the
    cell grid.

\*---------------------------------------------------------------------------*/

#ifndef cellWeights_H
#define cellWeights_H

#include "couplingWeights.H"

namespace Foam
{

class cellWeights : public couplingWeights
{
public:

    TypeName("cell");

    explicit cellWeights(const liggfoam::UniformGrid& grid);

    void stencil(double x, double y, label* cells, double* weights) const override;
};

}

#endif
