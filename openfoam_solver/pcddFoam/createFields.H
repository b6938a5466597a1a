Info<< "Reading gas properties from constant/transportProperties\n" << endl;

IOdictionary transportProperties
(
    IOobject
    (
        "transportProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// Density and dynamic viscosity of the gas, as physics.md gives them.
const dimensionedScalar rhoGas("rho", dimDensity, transportProperties);
const dimensionedScalar muGas("mu", dimDynamicViscosity, transportProperties);

if (rhoGas.value() <= 0 || muGas.value() <= 0)
{
    FatalIOErrorInFunction(transportProperties)
        << "rho and mu must be positive, got rho = " << rhoGas.value()
        << ", mu = " << muGas.value() << exit(FatalIOError);
}

const dimensionedScalar nu("nu", muGas/rhoGas);

Info<< "Reading field p (kinematic pressure)\n" << endl;
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject
    (
        "U",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field eps (gas volume fraction)\n" << endl;
volScalarField eps
(
    IOobject
    (
        "eps",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

if (min(eps).value() <= 0 || max(eps).value() > 1)
{
    FatalErrorInFunction
        << "eps must lie in (0, 1], got min " << min(eps).value()
        << ", max " << max(eps).value() << " in " << eps.objectPath()
        << exit(FatalError);
}

// Remember eps of the previous step from now on (d(eps)/dt).
eps.oldTime();

Info<< "Reading constant/couplingProperties\n" << endl;
IOdictionary couplingProperties
(
    IOobject
    (
        "couplingProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// The CFD step must hold a whole number of DEM steps (one exchange each).
{
    const scalar demDeltaT = couplingProperties.get<scalar>("demTimeStep");
    const scalar ratio = runTime.deltaTValue()/demDeltaT;
    if (demDeltaT <= 0 || ratio < 1 - 1e-9 || mag(ratio - std::round(ratio)) > 1e-9*ratio)
    {
        FatalIOErrorInFunction(couplingProperties)
            << "the CFD step deltaT = " << runTime.deltaTValue()
            << " s is not a whole multiple of demTimeStep = " << demDeltaT
            << " s (ratio " << ratio << ")" << exit(FatalIOError);
    }
    Info<< "DEM steps per CFD step: " << label(std::round(ratio)) << nl << endl;
}

couplingCloud cloud(mesh, couplingProperties);

// A periodic riser's mean pressure gradient (off in an open riser); a
// continued run goes on with the gradient of its time folder.
meanFlowDrive drive(mesh, couplingProperties);
if (drive.read(runTime.timePath()))
{
    Info<< "meanFlowDrive: G = " << drive.acceleration().y() << " m/s2 from "
        << runTime.timePath()/"meanFlowDrive" << nl << endl;
}
// A coupled run continued from a checkpoint's time folder goes on with its
// volume ramps (fed and removed particles); none in 0/.
if (args.found("couple") && cloud.readRampState(runTime.timePath()))
{
    Info<< "couplingCloud: volume ramps of " << cloud.rampingIn() << " particles coming in and "
        << cloud.fadingOut() << " going out, from " << runTime.timePath()/"couplingRamp" << nl << endl;
}
porosityProbes probes(runTime, couplingProperties, cloud);

// The 2D voidage; a continued run reads the one of its time folder, the
// previous step's for the first d(eps2D)/dt (couplingCloud::setVolumeRate).
volScalarField eps2D
(
    IOobject
    (
        "eps2D",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);
{
    IOobject stored("eps2D", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::NO_WRITE);
    if (stored.typeHeaderOk<volScalarField>(true))
    {
        eps2D = volScalarField(stored, mesh);
    }
}
eps2D.oldTime();

// Force of the gas on the particles per unit volume [N/m3]; the gas feels -Fp.
volVectorField Fp
(
    IOobject
    (
        "Fp",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedVector("zero", dimForce/dimVolume, Zero),
    zeroGradientFvPatchVectorField::typeName
);

// The particles' drag linearised per cell [kg/m3/s] (couplingCloud::
// setDragCoefficient): with dragCoupling semiImplicit (default) the gas
// feels -Fp - K (U - U^n), stable in dense cells; with explicit (K = 0) -Fp
// alone, stable only while dt K / (rho_g eps) stays below about 1.
const word dragCoupling
(
    couplingProperties.get<word>("dragCoupling")
);
if (dragCoupling != "semiImplicit" && dragCoupling != "explicit")
{
    FatalIOErrorInFunction(couplingProperties)
        << "dragCoupling must be semiImplicit or explicit, got " << dragCoupling
        << exit(FatalIOError);
}
const bool semiImplicitDrag = dragCoupling == "semiImplicit";
Info<< "dragCoupling " << dragCoupling << nl << endl;

// momentumCoupling twoWay (default): the gas takes the particles' drag back;
// oneWay: the particles feel the gas, the gas feels no drag (Fp and K stay
// zero; its porosity still comes from the particles): a verification mode,
// e.g. a particle settling in gas that stays at rest.
const word momentumCoupling
(
    couplingProperties.get<word>("momentumCoupling")
);
if (momentumCoupling != "twoWay" && momentumCoupling != "oneWay")
{
    FatalIOErrorInFunction(couplingProperties)
        << "momentumCoupling must be twoWay or oneWay, got " << momentumCoupling
        << exit(FatalIOError);
}
const bool twoWayMomentum = momentumCoupling == "twoWay";
Info<< "momentumCoupling " << momentumCoupling << nl << endl;
volScalarField Kdrag
(
    IOobject
    (
        "Kdrag",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    dimensionedScalar("zero", dimDensity/dimTime, 0.0),
    zeroGradientFvPatchScalarField::typeName
);

// pseudo2D study (the study's reading) or consistent: how much of the
// slab's drag the gas takes (pseudo2DReaction.H).
const word pseudo2D(couplingProperties.get<word>("pseudo2d"));
if (pseudo2D != "study" && pseudo2D != "consistent")
{
    FatalIOErrorInFunction(couplingProperties)
        << "pseudo2d must be study or consistent, got " << pseudo2D << exit(FatalIOError);
}
const bool consistentPseudo2D = pseudo2D == "consistent";
Info<< "pseudo2d " << pseudo2D << nl << endl;

const bool particleVoidage = cloud.mode() != couplingCloud::sourceMode::none;
if (particleVoidage)
{
    cloud.setVoidage(eps2D, eps);
    if (twoWayMomentum)
    {
        cloud.setSource(Fp);
        #include "pseudo2DReaction.H"
    }
}

surfaceScalarField epsf("epsf", fvc::interpolate(eps));

// d(eps)/dt of the continuity equation (couplingCloud::setVolumeRate), and
// the net gas volume rate [m3/s] the 2D-to-3D mapping alone would have made
// in the step, taken out of it with continuityVolume conserving.
volScalarField epsRate
(
    IOobject("epsRate", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("zero", dimless/dimTime, 0.0),
    zeroGradientFvPatchScalarField::typeName
);
scalar mappingVolumeRate = 0;

// The inlet value of 0/U is the superficial velocity u0 (the gas volume
// flux per area); U itself is interstitial, so its inlet face value is
// u0/eps of the face, reset whenever eps changes (setInletVelocity.H).
// The superficial value comes from the initial conditions (0/U) even in a
// run continued from a later time folder, whose U holds u0/eps there.
const label inletPatchU = mesh.boundaryMesh().findPatchID("inlet");
const vectorField inletSuperficial
(
    volVectorField
    (
        IOobject("U", runTime.timeName(0), mesh, IOobject::MUST_READ, IOobject::NO_WRITE, false),
        mesh
    ).boundaryField()[inletPatchU]
);
const scalar inletRampStart(couplingProperties.get<scalar>("inletRampStart"));
const scalar inletRampTime(couplingProperties.get<scalar>("inletRampTime"));
const bool inletRamped = inletRampStart > 0 || inletRampTime > 0;
if (inletRamped)
{
    Info<< "inlet velocity 0 until " << inletRampStart << " s, then rising to u0 over "
        << inletRampTime << " s" << nl << endl;
}
#include "setInletVelocity.H"

// phi: face flux of the interstitial velocity; epsPhi = epsf*phi is the
// gas volume flux that enters the continuity equation.
#include "createPhi.H"

surfaceScalarField epsPhi
(
    IOobject
    (
        "epsPhi",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    epsf*phi
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

// Patches whose volume flux the mass balance reports.
const label inletPatch = mesh.boundaryMesh().findPatchID("inlet");
const label outletPatch = mesh.boundaryMesh().findPatchID("outlet");

if (inletPatch < 0 || outletPatch < 0)
{
    FatalErrorInFunction
        << "the mesh needs patches named inlet and outlet, it has "
        << mesh.boundaryMesh().names() << exit(FatalError);
}

// fvc::reconstruct with the mesh's part computed once (the mesh is static).
const fluxReconstruction reconstructFlux(mesh);
