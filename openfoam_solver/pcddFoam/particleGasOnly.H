/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    -particleGasOnly: write the gas at the particles and the cell fields it comes
    from at the start time, and stop without solving.

\*---------------------------------------------------------------------------*/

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
