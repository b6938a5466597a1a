#include "couplingWeights.H"

namespace Foam
{
    defineTypeNameAndDebug(couplingWeights, 0);
    defineRunTimeSelectionTable(couplingWeights, grid);
}


Foam::couplingWeights::couplingWeights(const liggfoam::UniformGrid& grid)
:
    grid_(grid)
{}


Foam::autoPtr<Foam::couplingWeights> Foam::couplingWeights::New
(
    const word& name,
    const liggfoam::UniformGrid& grid
)
{
    auto member = gridConstructorTablePtr_->cfind(name);
    if (!member.found())
    {
        FatalErrorInFunction
            << "couplingWeights " << name << " is none of "
            << gridConstructorTablePtr_->sortedToc() << exit(FatalError);
    }
    return member()(grid);
}
