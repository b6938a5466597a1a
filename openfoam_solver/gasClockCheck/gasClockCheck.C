/*---------------------------------------------------------------------------*\
Application
    gasClockCheck

Description
    Drives a gas case's clock (OpenFOAM's Time, as pcddFoam's loop advances
    it: runTime++ from the case's start time with its deltaT) through a
    number of exchanges, and at each one checks it against the DEM time
    LIGGGHTS would send at that exchange (atime + steps*dt, DEM steps per
    exchange given) with the check pcddFoam applies (liggfoam/clocks.h).
    Prints the worst difference in seconds and as a share of the DEM step,
    and the first exchange the check refused (0: none). No mesh is read.

Usage
    gasClockCheck -case DIR -exchanges N -demSteps K [-demStart STEP]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOstreams.H"
#include "error.H"

#include "liggfoam/clocks.h"

#include <cmath>
#include <cstdint>

using namespace Foam;

int main(int argc, char* argv[])
{
    argList::noParallel();
    argList::addOption("exchanges", "N", "exchanges to drive the clock through");
    argList::addOption("demSteps", "K", "DEM steps per exchange (the CFD step / the DEM step)");
    argList::addOption("demStart", "STEP", "the DEM step of the gas case's start time (a resumed run's)");
    #include "setRootCase.H"
    #include "createTime.H"

    const label exchanges = args.opt<label>("exchanges");
    const label demSteps = args.opt<label>("demSteps");
    const std::int64_t demStart = args.found("demStart") ? args.opt<label>("demStart") : 0;
    const double demDt = runTime.deltaTValue()/demSteps;
    // LIGGGHTS's clock: its time at the start step (atime, what a restart
    // file holds) plus the steps since, each a product, never a sum
    const double atime = demStart*demDt;

    double worst = 0;
    label refused = 0;
    for (label e = 1; e <= exchanges; ++e)
    {
        runTime++;
        const double demTime = atime + static_cast<double>(e*demSteps)*demDt;
        const double gap = std::fabs(demTime - runTime.value());
        if (gap > worst)
        {
            worst = gap;
        }
        if (refused == 0 && !liggfoam::same_dem_step(demTime, runTime.value(), demDt))
        {
            refused = e;
        }
    }
    Info<< "gasClockCheck: exchanges " << exchanges << ", gas time " << runTime.value()
        << " s, worst difference " << worst << " s, " << worst/demDt << " of a DEM step, first refused "
        << refused << endl;
    if (refused)
    {
        // OpenFOAM's own exit status 1 (main's return value is not passed on
        // by this build's libraries)
        FatalErrorInFunction
            << "the clocks differ by more than the check allows at exchange " << refused
            << exit(FatalError);
    }
    return 0;
}
