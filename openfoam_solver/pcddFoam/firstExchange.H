/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    The first exchange of a coupled run: the first particles define the
    porosity of the start time, and the DEM side gets the gas at them.

\*---------------------------------------------------------------------------*/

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
