/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    The link to the DEM side (coupled: -couple ADDRESS) and the run's guards
    and checkpoint interval from constant/couplingProperties.

\*---------------------------------------------------------------------------*/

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
const label checkpointEvery = couplingProperties.get<label>("checkpointExchanges");
