/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    After the gas solve: the gas at the particles to the DEM side and, every
    checkpointEvery exchanges, a checkpoint's gas half (standalone: the gas at
    the particles at each write).

\*---------------------------------------------------------------------------*/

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
        writeState();
    }
}
else if (runTime.writeTime() && cloud.size())
{
    // What the DEM side would receive: gas at the particles.
    const volVectorField gradP(drive.pressureGradient(p, rhoGas));
    cloud.writeParticleGas(runTime.timePath()/"particleGas", U, gradP, eps);
}
