// Momentum of the gas, per unit gas density, in conservative form. The
// continuity-error term is zero for a converged flux and keeps the
// equation bounded while it is not.
const volScalarField epsNu("epsNu", eps*nu);

fvVectorMatrix UEqn
(
    fvm::ddt(eps, U) + fvm::div(epsPhi, U)
  - fvm::Sp(epsRate + fvc::div(epsPhi), U)
  - fvm::laplacian(epsNu, U)
  - fvc::div(epsNu*T(fvc::grad(U)))
    // The linearised part of the particles' drag, -K (U - U^n) (K = 0 when
    // explicit), both halves at the cell centre: in the same cell they
    // cancel as U -> U^n however large K is
  + fvm::Sp(Kdrag/rhoGas, U)
  - Kdrag*U.oldTime()/rhoGas
);

UEqn.relax();

volScalarField rAU(1.0/UEqn.A());
surfaceScalarField rAUf("Dp", fvc::interpolate(rAU));

// Body forces as face fluxes, so that they balance the pressure gradient
// face by face: gravity on the gas (eps g), a periodic riser's mean
// pressure gradient (eps G, meanFlowDrive; zero otherwise) and the reaction
// of the particle forces (-Fp/rho_gas).
const dimensionedVector bodyAcceleration("bodyAcceleration", dimAcceleration, g.value() + drive.acceleration());
surfaceScalarField phiForces
(
    rAUf*epsf*(bodyAcceleration & mesh.Sf()) - fvc::flux(rAU*Fp/rhoGas)
);

if (pimple.momentumPredictor())
{
    solve
    (
        UEqn
     ==
        reconstructFlux
        (
            (phiForces/rAUf - epsf*fvc::snGrad(p)*mesh.magSf())
        )
    );
}
