/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    Writing the state a run continues from, and the numerical guards: the first
    problem any rank found stops the run, with the time step named (the DEM
    side is told first).

\*---------------------------------------------------------------------------*/

// The state a continued run starts from: the time folder, the particles'
// volume ramps and the mean-flow drive (a checkpoint's gas half, the end of
// a coupled run, and the fields at a fault).
auto writeState = [&]()
{
    runTime.writeNow();
    cloud.writeRampState(runTime.timePath());
    drive.write(runTime.timePath());
};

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
    writeState();
    steps.speak();  // on a step the log is quiet about
    Info<< "pcddFoam: the fields at the fault are in " << runTime.timePath() << endl;
    if (link) link->abort(message);
    FatalErrorInFunction << message.c_str() << exit(FatalError);
};
