/*---------------------------------------------------------------------------*\
Class
    Foam::fluxReconstruction

Description
    fvc::reconstruct of a face flux field on a static mesh, with the mesh's
    part of it, inv(sum_f Sf Sf/|Sf|) and Sf/|Sf|, computed once instead of
    at every call: the same expression and operands, so the same cell
    values to the bit, without the tensor fields (outer products, sums,
    inverses) it would otherwise build twice per time step.

\*---------------------------------------------------------------------------*/

#ifndef fluxReconstruction_H
#define fluxReconstruction_H

#include "fvCFD.H"
#include "extrapolatedCalculatedFvPatchField.H"

namespace Foam
{

class fluxReconstruction
{
    const fvMesh& mesh_;
    const surfaceVectorField SfHat_;
    const volTensorField inverse_;

public:

    explicit fluxReconstruction(const fvMesh& mesh)
    :
        mesh_(mesh),
        SfHat_("SfHat", mesh.Sf()/mesh.magSf()),
        inverse_("reconstructInverse", inv(fvc::surfaceSum(SfHat_*mesh.Sf())))
    {
        if (mesh.moving() || mesh.topoChanging())
        {
            FatalErrorInFunction
                << "the flux reconstruction keeps the mesh's geometry: a moving"
                << " or changing mesh needs fvc::reconstruct" << exit(FatalError);
        }
    }

    //- The cell vectors whose face components are the fluxes ssf
    tmp<volVectorField> operator()(const surfaceScalarField& ssf) const
    {
        tmp<volVectorField> tfield
        (
            new volVectorField
            (
                IOobject
                (
                    "volIntegrate(" + ssf.name() + ')',
                    ssf.instance(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE
                ),
                inverse_ & fvc::surfaceSum(SfHat_*ssf),
                extrapolatedCalculatedFvPatchField<vector>::typeName
            )
        );
        tfield.ref().correctBoundaryConditions();
        return tfield;
    }

    tmp<volVectorField> operator()(const tmp<surfaceScalarField>& tssf) const
    {
        tmp<volVectorField> tfield((*this)(tssf()));
        tssf.clear();
        return tfield;
    }
};

} // End namespace Foam

#endif
