/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Application
    pcddFoam

Description
    Transient solver for the gas phase of CFD-DEM in a pseudo-2D riser: the
    volume-averaged incompressible Navier-Stokes equations (physics.md 3.3)

        d(eps)/dt + div(eps U) = 0   (d(eps)/dt: couplingCloud::setVolumeRate)
        d(eps U)/dt + div(eps U U)
            = - eps grad(p) + div(eps nu (grad U + grad U^T)) + eps g - Fp/rho

    with p the kinematic pressure [m2/s2] (p/rho_gas), eps the gas volume
    fraction of each cell from the particles' exact area fraction (PAF,
    physics.md 3.1) or, without particles, from 0/eps, and Fp the particle
    forces per unit volume. PIMPLE pressure-velocity coupling (the source
    study uses SIMPLER). Particles: constant/couplingProperties.

    Each time step adds a row to postProcessing/gasSteps.csv (stepLog.H):
    the riser's pressure drop, the gas volume flows in and out and their
    imbalance, the largest Courant number; the log gets a step's whole block
    (with its "massBalance" and "momentumExchange" lines) every logEvery
    steps of controlDict (0: at each write of the gas fields).

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"
#include "couplingCloud.H"
#include "demLink.H"
#include "porosityProbes.H"
#include "phaseTimer.H"
#include "gasFieldGuard.H"
#include "fluxReconstruction.H"
#include "meanFlowDrive.H"
#include "stepLog.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    #include "setOptions.H"

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "readGravitationalAcceleration.H"
    #include "createFields.H"

    #include "particleGasOnly.H"

    #include "createDemLink.H"

    stepLog steps(runTime, drive.active());

    #include "numericalGuards.H"

    Info<< "\nStarting time loop\n" << endl;

    enum phase { receiving, particles, gasSolve, writing, gasAtParticles, sending };
    phaseTimer timer
    (
        {"receive", "particles", "gas solve", "writing", "gas at the particles", "send"}
    );

    // The receive (with the wait for the DEM side) is timed too: the timer
    // starts before the loop condition.
    while ((timer.start(receiving), link ? link->receive(cloud, runTime) : runTime.run()))
    {
        timer.start(particles);
        #include "firstExchange.H"

        steps.beginStep();
        #include "CourantNo.H"
        steps.set("courant_max", CoNum);

        ++runTime;
        // The Courant number of the step now taken (CourantNo.H's CoNum is
        // its global maximum: the cell is looked for only above the limit)
        if (CoNum > maxCourant)
        {
            stopOnProblem({courantAbove(phi, runTime.deltaTValue(), maxCourant)});
        }

        Info<< "Time = " << runTime.timeName() << nl << endl;

        #include "particleSources.H"

        timer.start(gasSolve);
        bool firstCorrection = true;  // the drive's first of the step (meanFlowDrive)
        while (pimple.loop())
        {
            #include "UEqn.H"

            while (pimple.correct())
            {
                #include "pEqn.H"
            }
        }

        #include "massBalance.H"
        drive.report(epsPhi, U, eps, nu, rhoGas, runTime.value(), steps);

        stopOnProblem
        ({
            firstNotFinite(U, "gas velocity U"),
            firstNotFinite(p, "kinematic pressure p")
        });

        timer.start(writing);
        if (runTime.write()) drive.write(runTime.timePath());

        #include "gasToParticles.H"

        timer.stop();
        timer.countStep();
        runTime.printExecutionTime(Info);
        steps.endStep();
    }
    timer.stop();
    // The run's execution time, whichever step the log last showed whole
    runTime.printExecutionTime(Info);

    if (link)
    {
        writeState();
        link->finish();
    }

    timer.report();
    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
