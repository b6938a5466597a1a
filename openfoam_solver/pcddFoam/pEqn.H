{
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p));

    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA) + rAUf*fvc::ddtCorr(U, phi)
    );

    if (p.needReference())
    {
        adjustPhi(phiHbyA, U, p);
    }

    phiHbyA += phiForces;

    // A periodic riser: the mean pressure gradient that holds u0, in the
    // flux before the projection (meanFlowDrive).
    drive.constrainFlux(phiHbyA, phiForces, epsf, rAUf, runTime.value(), firstCorrection);
    firstCorrection = false;

    // The pressure term of the momentum equation is eps grad(p), so the
    // interstitial flux is phiHbyA - epsf rAUf snGrad(p) |Sf| and the gas
    // volume flux epsf times that.
    const surfaceScalarField Dp("Dp", epsf*rAUf);

    constrainPressure(p, U, phiHbyA, Dp);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix pEqn
        (
            fvm::laplacian(epsf*Dp, p)
         ==
            epsRate + fvc::div(epsf*phiHbyA)
        );

        pEqn.setReference(pRefCell, pRefValue);

        pEqn.solve(mesh.solver(p.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - pEqn.flux()/epsf;
            epsPhi = epsf*phi;

            p.relax();

            U = HbyA + rAU*reconstructFlux((phiForces - pEqn.flux()/epsf)/rAUf);
            U.correctBoundaryConditions();
        }
    }
}
