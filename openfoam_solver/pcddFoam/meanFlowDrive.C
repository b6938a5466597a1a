#include "meanFlowDrive.H"
#include "stepLog.H"

#include "wallFvPatch.H"

#include <fstream>

Foam::meanFlowDrive::meanFlowDrive(const fvMesh& mesh, const dictionary& couplingProperties)
:
    mesh_(mesh),
    active_(couplingProperties.found("meanFlow")),
    superficial_(0),
    rampStart_(0),
    rampTime_(0),
    acceleration_(0),
    predictedBefore_(0)
{
    if (!active_) return;
    const dictionary& d = couplingProperties.subDict("meanFlow");
    superficial_ = d.get<scalar>("superficialVelocity");
    rampStart_ = d.get<scalar>("rampStart");
    rampTime_ = d.get<scalar>("rampTime");
    if (rampStart_ < 0 || rampTime_ < 0)
    {
        FatalIOErrorInFunction(d)
            << "rampStart and rampTime must be >= 0, got " << rampStart_ << ", " << rampTime_
            << exit(FatalIOError);
    }
    Info<< "meanFlowDrive: a periodic riser driven by a mean pressure gradient holding the"
        << " superficial gas velocity at " << superficial_ << " m/s" << nl << endl;
}


Foam::scalar Foam::meanFlowDrive::target(scalar t) const
{
    const scalar since = t - rampStart_;
    const scalar share =
        rampTime_ > 0 ? max(scalar(0), min(scalar(1), since/rampTime_))
      : (since >= -0.5*mesh_.time().deltaTValue() ? scalar(1) : scalar(0));
    return share*superficial_;
}


void Foam::meanFlowDrive::constrainFlux
(
    surfaceScalarField& phiHbyA,
    surfaceScalarField& phiForces,
    const surfaceScalarField& epsf,
    const surfaceScalarField& rAUf,
    scalar t,
    bool first
)
{
    if (!active_) return;
    // The body-force flux keeps each correction's increment, so the next
    // correction's prediction holds it and its increment adds to it.
    const scalar predicted = faceMean(epsf*phiHbyA);
    // (a face flux: oriented, as Sf is; its component is not by itself)
    surfaceScalarField perUnit(rAUf*epsf*mesh_.Sf().component(vector::Y));
    perUnit.setOriented();
    const scalar response = faceMean(epsf*perUnit);
    if (first) predictedBefore_ = predicted;
    const scalar increment = (target(t) - predicted)/response;
    acceleration_ += increment;
    const dimensionedScalar dG("dG", dimAcceleration, increment);
    phiHbyA += dG*perUnit;
    phiForces += dG*perUnit;
}


Foam::scalar Foam::meanFlowDrive::faceMean(const surfaceScalarField& epsPhi) const
{
    // The volume mean of the upward velocity of a face flux over the riser
    // (of the superficial velocity for the gas volume flux): each face's
    // flux times the height of its owner cell (V / |Sf| on the uniform
    // grid), summed, over the volume; the cyclic faces once, from the
    // patch whose normal points up.
    const surfaceVectorField& Sf = mesh_.Sf();
    const surfaceScalarField& magSf = mesh_.magSf();
    const scalarField& V = mesh_.V();
    const labelUList& owner = mesh_.owner();
    scalar sum = 0;
    forAll(epsPhi, facei)
    {
        const vector& s = Sf[facei];
        if (mag(s.y()) > 0.5*magSf[facei])
        {
            sum += sign(s.y())*epsPhi[facei]*V[owner[facei]]/magSf[facei];
        }
    }
    forAll(mesh_.boundary(), patchi)
    {
        const fvPatch& patch = mesh_.boundary()[patchi];
        if (!patch.coupled()) continue;
        const vectorField& s = Sf.boundaryField()[patchi];
        const scalarField& area = magSf.boundaryField()[patchi];
        const scalarField& f = epsPhi.boundaryField()[patchi];
        const labelUList& cells = patch.faceCells();
        forAll(s, facei)
        {
            if (s[facei].y() > 0.5*area[facei]) sum += f[facei]*V[cells[facei]]/area[facei];
        }
    }
    return returnReduce(sum, sumOp<scalar>())/gSum(V);
}


Foam::tmp<Foam::volVectorField> Foam::meanFlowDrive::pressureGradient
(
    const volScalarField& p,
    const dimensionedScalar& rho
) const
{
    if (!active_) return tmp<volVectorField>::New("gradP", rho*fvc::grad(p));
    return tmp<volVectorField>::New
    (
        "gradP",
        rho*(fvc::grad(p) - dimensionedVector("G", dimAcceleration, acceleration()))
    );
}


void Foam::meanFlowDrive::report
(
    const surfaceScalarField& epsPhi,
    const volVectorField& U,
    const volScalarField& eps,
    const dimensionedScalar& nu,
    const dimensionedScalar& rho,
    scalar t,
    stepLog& steps
) const
{
    if (!active_) return;
    // The walls' force on the gas along y [N]: rho nu eps snGrad(U_y) |Sf|.
    scalar wallForce = 0;
    forAll(mesh_.boundary(), patchi)
    {
        const fvPatch& patch = mesh_.boundary()[patchi];
        if (!isA<wallFvPatch>(patch)) continue;
        const scalarField gradUy(U.boundaryField()[patchi].snGrad()().component(vector::Y));
        wallForce += gSum(eps.boundaryField()[patchi]*gradUy*patch.magSf());
    }
    wallForce *= rho.value()*nu.value();
    const scalarField& V = mesh_.V();
    const scalar cells = gSum(eps.primitiveField()*U.primitiveField().component(vector::Y)*V)/gSum(V);
    const scalar superficial = faceMean(epsPhi);
    steps.set("superficial", superficial);
    steps.set("cells", cells);
    steps.set("predicted", predictedBefore_);
    steps.set("target", target(t));
    steps.set("dpdy", -rho.value()*acceleration_);
    steps.set("wall_force_gas", wallForce);
    Info<< "meanFlowDrive: superficial = " << superficial
        << " cells = " << cells
        << " predicted = " << predictedBefore_
        << " target = " << target(t)
        << " [m/s] dpdy = " << -rho.value()*acceleration_
        << " [Pa/m] wallForceOnGas = " << wallForce << " [N]" << endl;
}


void Foam::meanFlowDrive::write(const fileName& timePath) const
{
    if (!active_ || !Pstream::master()) return;
    std::ofstream out(timePath/"meanFlowDrive");
    out.precision(17);
    out << "# G [m/s2]: the mean kinematic pressure gradient -dp/dy driving the periodic riser\n"
        << acceleration_ << '\n';
}


bool Foam::meanFlowDrive::read(const fileName& timePath)
{
    if (!active_) return false;
    std::ifstream in(timePath/"meanFlowDrive");
    if (!in) return false;
    std::string comment;
    std::getline(in, comment);
    if (!(in >> acceleration_))
    {
        FatalErrorInFunction << "cannot read " << timePath/"meanFlowDrive" << exit(FatalError);
    }
    return true;
}
