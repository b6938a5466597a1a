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

    Each time step logs one "massBalance" line: inlet and outlet gas volume
    flux, the rate of change of gas volume in the domain, and the imbalance.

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

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Volume-averaged gas solver of a pseudo-2D CFD-DEM riser"
        " (liggfoam: PAF voidage, PCDD drag)."
    );

    argList::addBoolOption
    (
        "particleGasOnly",
        "write <startTime>/particleGas (the gas at the particles from the fields"
        " of the start time) and the cell fields gradP, Fp and eps it comes"
        " from, and stop, without solving"
    );

    argList::addOption
    (
        "couple",
        "address",
        "run coupled with the DEM side connecting to unix:PATH or tcp:HOST:PORT"
    );
    argList::addOption
    (
        "couplingSchedule",
        "lockstep|overlapped",
        "lockstep (default): the DEM side waits for the gas of each step;"
        " overlapped: it runs with the gas of the previous step while this"
        " side solves (coupling/PROTOCOL.md)"
    );
    argList::addOption
    (
        "couplingTimeout",
        "seconds",
        "longest wait for the DEM side (default 120)"
    );

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "readGravitationalAcceleration.H"
    #include "createFields.H"

    if (args.found("particleGasOnly"))
    {
        // The gas at the particles and the cell fields it comes from (and
        // the source the particles' forces make), as the solver has them.
        volVectorField gradP(drive.pressureGradient(p, rhoGas));
        cloud.writeParticleGas(runTime.timePath()/"particleGas", U, gradP, eps);
        gradP.write();
        Fp.write();
        eps.write();
        Info<< "Wrote " << runTime.timePath()/"particleGas" << " for "
            << cloud.size() << " particles, and gradP, Fp, eps\nEnd\n" << endl;
        return 0;
    }

    // Coupled: the DEM side drives the steps (one exchange each) and ends
    // the run; standalone: the time loop of controlDict.
    std::unique_ptr<demLink> link;
    const word schedule(args.getOrDefault<word>("couplingSchedule", "lockstep"));
    if (schedule != "lockstep" && schedule != "overlapped")
    {
        FatalErrorInFunction
            << "-couplingSchedule must be lockstep or overlapped, not "
            << schedule << exit(FatalError);
    }
    // Read whether coupled or not, so that a case missing it fails either way.
    const scalar maxParticleCfl = couplingProperties.get<scalar>("maxParticleCfl");
    if (args.found("couple"))
    {
        link.reset
        (
            new demLink
            (
                std::string(args.get<string>("couple")),
                args.getOrDefault<scalar>("couplingTimeout", 120),
                cloud,
                runTime,
                couplingProperties.get<scalar>("demTimeStep"),
                couplingProperties.getOrDefault<label>("capacity", 10000000),
                schedule,
                maxParticleCfl
            )
        );
    }

    // Every key of system/caseParameters is read without a default of the
    // solver's own: the case generator writes each one (a missing one is
    // an error naming it).
    const scalar maxCourant = couplingProperties.get<scalar>("maxCourant");
    const label checkpointEvery = couplingProperties.get<label>("checkpointEvery");

    // Numerical guards: the first problem any rank found stops the run,
    // with the time step named (the DEM side is told first).
    auto stopOnProblem = [&](std::initializer_list<std::string> problems)
    {
        std::string bad;
        for (const std::string& problem : problems)
        {
            if (bad.empty()) bad = problem;
        }
        label found = bad.empty() ? 0 : 1;
        reduce(found, sumOp<label>());
        if (!found) return;
        if (bad.empty()) bad = "a numerical guard stopped another rank";
        const std::string message =
            "time step " + std::to_string(runTime.timeIndex()) + " (t = "
          + std::to_string(runTime.value()) + " s): " + bad;
        // The fields as the guard found them, for inspection (the run is
        // continued from the newest checkpoint before the fault).
        runTime.writeNow();
        cloud.writeRampState(runTime.timePath());
        drive.write(runTime.timePath());
        Info<< "pcddFoam: the fields at the fault are in " << runTime.timePath() << endl;
        if (link) link->abort(message);
        FatalErrorInFunction << message.c_str() << exit(FatalError);
    };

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
        if (link && link->firstExchange())
        {
            // The first particles also define the porosity of the start
            // time, so that d(eps)/dt of the first step is their motion,
            // not their appearance (a continued run has it from its time
            // folder).
            if (link->exchanges() == 1) cloud.setVoidage(eps2D, eps);
            const volVectorField gradP(drive.pressureGradient(p, rhoGas));
            link->sendInitial(cloud, U, gradP, eps);
        }

        #include "CourantNo.H"

        ++runTime;
        // The Courant number of the step now taken (CourantNo.H's CoNum is
        // its global maximum: the cell is looked for only above the limit)
        if (CoNum > maxCourant)
        {
            stopOnProblem({courantAbove(phi, runTime.deltaTValue(), maxCourant)});
        }

        Info<< "Time = " << runTime.timeName() << nl << endl;

        // Particles of this step: PAF voidage and momentum source.
        if (particleVoidage || link)
        {
            if (!link) cloud.update(runTime.value());
            cloud.setVoidage(eps2D, eps);
            if (twoWayMomentum)
            {
                cloud.setSource(Fp);
                if (semiImplicitDrag) cloud.setDragCoefficient(Kdrag, U);
                #include "pseudo2DReaction.H"
            }
            stopOnProblem({firstNotFinite(Fp, "particle momentum source Fp")});
            mappingVolumeRate = cloud.setVolumeRate(eps2D, eps, epsRate);
            epsf = fvc::interpolate(eps);
            #include "setInletVelocity.H"
            // Coupled, the particles are those of the step's start (sent by
            // the DEM side before it advances); standalone, of its end.
            const scalar particleTime =
                link ? runTime.value() - runTime.deltaTValue() : runTime.value();
            probes.sample
            (
                cloud, particleTime, label(std::round(particleTime/runTime.deltaTValue()))
            );
        }
        else
        {
            epsRate = fvc::ddt(eps);
            if (inletRamped)
            {
                #include "setInletVelocity.H"
            }
        }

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
        drive.report(epsPhi, U, eps, nu, rhoGas, runTime.value());

        stopOnProblem
        ({
            firstNotFinite(U, "gas velocity U"),
            firstNotFinite(p, "kinematic pressure p")
        });

        timer.start(writing);
        if (runTime.write()) drive.write(runTime.timePath());

        timer.start(gasAtParticles);
        if (link)
        {
            const volVectorField gradP(drive.pressureGradient(p, rhoGas));
            link->prepare(cloud, U, gradP, eps);
            timer.start(sending);
            link->post();
            // A checkpoint's gas half: the time folder of the step just
            // solved, matching the DEM's restart file written at the same
            // time, before its next exchange (every checkpointEvery steps).
            if (checkpointEvery > 0 && link->exchanges() % checkpointEvery == 0)
            {
                runTime.writeNow();
                cloud.writeRampState(runTime.timePath());
                drive.write(runTime.timePath());
            }
        }
        else if (runTime.writeTime() && cloud.size())
        {
            // What the DEM side would receive: gas at the particles.
            const volVectorField gradP(drive.pressureGradient(p, rhoGas));
            cloud.writeParticleGas(runTime.timePath()/"particleGas", U, gradP, eps);
        }

        timer.stop();
        timer.countStep();
        runTime.printExecutionTime(Info);
    }
    timer.stop();

    if (link)
    {
        runTime.writeNow();
        cloud.writeRampState(runTime.timePath());
        drive.write(runTime.timePath());
        link->finish();
    }

    timer.report();
    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
