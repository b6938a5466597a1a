/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::bilinearWeights

Description
    couplingWeights bilinear: the four cell centres around a particle with
    bilinear weights, constant beyond the outermost centres (no wall
    nodes); in a periodic riser a particle near the seam weighs the rows at
    both ends.

\*---------------------------------------------------------------------------*/

#ifndef bilinearWeights_H
#define bilinearWeights_H

#include <vector>

#include "couplingWeights.H"

namespace Foam
{

class bilinearWeights : public couplingWeights
{
    // The centres' x, and y with one more row beyond each end in a
    // periodic riser (standing for the row at the other end)
    std::vector<double> xs_, ys_;
    label extraRows_;

public:

    TypeName("bilinear");

    explicit bilinearWeights(const liggfoam::UniformGrid& grid);

    void stencil(double x, double y, label* cells, double* weights) const override;
};

}

#endif
