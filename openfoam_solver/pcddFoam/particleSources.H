/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    The particles of this step: the PAF voidage, the momentum source and its
    implicit part, the continuity equation's d(eps)/dt, the inlet and the
    porosity probes (without particles: the porosity of 0/eps).

\*---------------------------------------------------------------------------*/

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
