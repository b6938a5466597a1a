/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::meanFlowDrive

Description
    The gas drive of a periodic riser (no inlet, no outlet: cyclic patches
    in y): a uniform mean pressure gradient, -dp/dy = rho_gas G, whose
    kinematic part G [m/s2] is a body force eps G on the gas (beside its
    weight eps g) and enters the pressure gradient the particles feel. G is
    controlled so that the gas's superficial velocity, the volume mean of
    its upward volume flux over the riser, equals u0: before each pressure
    solve, the predicted flux's error e is removed by the increment
    dG = e / <eps_f^2 rAU_f> (its response to a uniform force through the
    momentum equation's diagonal), added to the flux and to the body
    forces, so that the pressure equation makes the flux and the velocity
    with it (the approach of OpenFOAM's meanVelocityForce, applied to the
    flux before the projection rather than to U after it). The body-force
    flux keeps each correction's increment, so a later correction of the
    step adds to it what the projection changed. Gain 1: G settles in two steps (the first puts
    it at (u0 - U)/dt plus the resistance, the second takes the
    acceleration out); what the pressure correction changes of the mean
    flux is taken out at the next correction.

    Read from the optional meanFlow sub-dictionary of couplingProperties:

        meanFlow
        {
            superficialVelocity 1.7;   // u0 [m/s]
            rampStart  0;              // u0 0 until then [s] ...
            rampTime   0;              // ... rising linearly over this [s]
        }

    Without it (an open riser) the drive is off and changes nothing. Its
    state (G) is written to TIME/meanFlowDrive with every time folder and
    read back by a continued run.

\*---------------------------------------------------------------------------*/

#ifndef meanFlowDrive_H
#define meanFlowDrive_H

#include "fvCFD.H"

namespace Foam
{

class stepLog;

class meanFlowDrive
{
    const fvMesh& mesh_;
    bool active_;
    scalar superficial_;
    scalar rampStart_;
    scalar rampTime_;

    //- G [m/s2]: the mean kinematic pressure gradient -dp/dy
    scalar acceleration_;

    //- The superficial velocity of the step's first predicted flux [m/s]
    scalar predictedBefore_;

public:

    meanFlowDrive(const fvMesh& mesh, const dictionary& couplingProperties);

    bool active() const { return active_; }

    //- G as a vector (zero when off)
    vector acceleration() const { return vector(0, acceleration_, 0); }

    //- The superficial velocity to hold at time t (the ramp)
    scalar target(scalar t) const;

    //- Before a pressure solve: G's increment that brings the volume mean
    //  of the predicted gas volume flux (epsf phiHbyA) to the target of the
    //  step's end time t, added to the flux and to the body-force flux
    void constrainFlux
    (
        surfaceScalarField& phiHbyA,
        surfaceScalarField& phiForces,
        const surfaceScalarField& epsf,
        const surfaceScalarField& rAUf,
        scalar t,
        bool first
    );

    //- The volume mean over the riser of the upward velocity of a face
    //  flux [m/s] (every row of faces across the riser, cyclic faces once):
    //  for the gas volume flux, its superficial velocity
    scalar faceMean(const surfaceScalarField& flux) const;

    //- The pressure gradient on the particles [Pa/m]: rho grad(p), less
    //  rho G along y when driven
    tmp<volVectorField> pressureGradient(const volScalarField& p, const dimensionedScalar& rho) const;

    //- The step's state: superficial velocities, the driving pressure
    //  gradient, the walls' force on the gas; a log line, and the step's
    //  row of gasSteps.csv
    void report(const surfaceScalarField& epsPhi, const volVectorField& U, const volScalarField& eps,
                const dimensionedScalar& nu, const dimensionedScalar& rho, scalar t, stepLog& steps) const;

    void write(const fileName& timePath) const;
    bool read(const fileName& timePath);
};

}

#endif
