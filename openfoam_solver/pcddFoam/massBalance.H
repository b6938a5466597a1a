// Gas volume balance of the step: what came in through the inlet, what
// left through the outlet, and how much the gas volume in the domain
// changed (sum of d(eps)/dt V, the continuity equation's; mappingSource:
// what the 2D-to-3D mapping alone would have added, left out when
// conserving). For a converged step the imbalance is the
// pressure solver's residual; the sum of cell continuity errors is its
// local counterpart.
{
    const scalar inflow = -gSum(epsPhi.boundaryField()[inletPatch]);
    const scalar outflow = gSum(epsPhi.boundaryField()[outletPatch]);
    const scalar gasVolumeRate = gSum(epsRate.primitiveField()*mesh.V());

    const scalar continuityError =
        gSum(mag(epsRate + fvc::div(epsPhi))().primitiveField()*mesh.V());

    // Pressure drop over the riser: area-weighted mean pressure of the
    // inlet face minus that of the outlet [Pa]; a periodic riser's is its
    // driving gradient's over the period (p itself is periodic there).
    const scalar inletArea = gSum(mesh.magSf().boundaryField()[inletPatch]);
    const scalar outletArea = gSum(mesh.magSf().boundaryField()[outletPatch]);
    const scalar pressureDrop = rhoGas.value()*
    (
        gSum(p.boundaryField()[inletPatch]*mesh.magSf().boundaryField()[inletPatch])/inletArea
      - gSum(p.boundaryField()[outletPatch]*mesh.magSf().boundaryField()[outletPatch])/outletArea
      + drive.acceleration().y()*mesh.bounds().span().y()
    );

    steps.set("pressure_drop", pressureDrop);
    steps.set("inlet", inflow);
    steps.set("outlet", outflow);
    const scalar imbalance = inflow - outflow - gasVolumeRate;
    steps.set("imbalance", imbalance);
    steps.set("mapping_source", mappingVolumeRate);

    Info<< "massBalance: inlet = " << inflow
        << " outlet = " << outflow
        << " dVgas/dt = " << gasVolumeRate
        << " imbalance = " << imbalance
        << " mappingSource = " << mappingVolumeRate
        << " sumLocalError = " << continuityError
        << " [m3/s] pressureDrop = " << pressureDrop << " [Pa]" << endl;

    if (cloud.size())
    {
        // Momentum exchanged: the force on the particles and, from the
        // source field, what the gas receives (equal and opposite).
        const vector onGas = -gSum(Fp.primitiveField()*mesh.V());
        // The semi-implicit part, -K (U - U^n): zero once an exchange has converged.
        const vector implicitPart =
            -gSum(Kdrag.primitiveField()*(U.primitiveField() - U.oldTime().primitiveField())*mesh.V());
        Info<< "momentumExchange: particles = " << cloud.size()
            << " onParticles = " << cloud.totalForce()
            << " onGas = " << onGas << " [N]"
            << " implicitPart = " << implicitPart
            << " volumeRampingIn = " << cloud.rampingIn()
            << " volumeFadingOut = " << cloud.fadingOut() << endl;
    }
}
