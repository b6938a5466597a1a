/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Application
    pcddFoam

Description
    Transient solver for the gas phase of CFD-DEM in a pseudo-2D riser: the
    volume-averaged incompressible Navier-Stokes equations (SPEC.md 3.3)

        d(eps)/dt + div(eps U) = 0
        d(eps U)/dt + div(eps U U)
            = - eps grad(p) + div(eps nu (grad U + grad U^T)) + eps g

    with p the kinematic pressure [m2/s2] (p/rho_gas) and eps the gas volume
    fraction (porosity) of each cell, read from 0/eps. PIMPLE
    pressure-velocity coupling (the source study uses SIMPLER).

    Each time step logs one "massBalance" line: inlet and outlet gas volume
    flux, the rate of change of gas volume in the domain, and the imbalance.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Volume-averaged gas solver of a pseudo-2D CFD-DEM riser"
        " (liggfoam: PAF voidage, PCDD drag)."
    );

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "readGravitationalAcceleration.H"
    #include "createFields.H"

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "CourantNo.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        // eps is constant in time until particles set it (they are added
        // by the coupling); storing the old time keeps d(eps)/dt exact.
        eps.oldTime();

        while (pimple.loop())
        {
            #include "UEqn.H"

            while (pimple.correct())
            {
                #include "pEqn.H"
            }
        }

        #include "massBalance.H"

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
