// Momentum of the gas, per unit gas density, in conservative form. The
// continuity-error term is zero for a converged flux and keeps the
// equation bounded while it is not.
const volScalarField epsNu("epsNu", eps*nu);

fvVectorMatrix UEqn
(
    fvm::ddt(eps, U) + fvm::div(epsPhi, U)
  - fvm::Sp(fvc::ddt(eps) + fvc::div(epsPhi), U)
  - fvm::laplacian(epsNu, U)
  - fvc::div(epsNu*T(fvc::grad(U)))
);

UEqn.relax();

volScalarField rAU(1.0/UEqn.A());
surfaceScalarField rAUf("Dp", fvc::interpolate(rAU));

// Body forces as face fluxes (gravity on the gas, eps g), so that they
// balance the pressure gradient face by face.
surfaceScalarField phiForces(rAUf*epsf*(g & mesh.Sf()));

if (pimple.momentumPredictor())
{
    solve
    (
        UEqn
     ==
        fvc::reconstruct
        (
            (phiForces/rAUf - epsf*fvc::snGrad(p)*mesh.magSf())
        )
    );
}
