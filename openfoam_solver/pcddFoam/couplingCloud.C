#include "couplingCloud.H"


#include "liggfoam/tensor_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingCloud::couplingCloud(const fvMesh& mesh, const dictionary& dict)
:
    mesh_(mesh),
    grid_{0, 0, 0, 0, 0, 0},
    thickness_(dict.get<scalar>("thickness")),
    epsMin_(dict.get<scalar>("epsMin")),
    mode_(sourceMode::none),
    loaded_(-1),
    rampSteps_(dict.get<label>("volumeRampSteps")),
    conservingVolume_(true),
    haveIds_(false)
{
    const dictionary& g = dict.subDict("grid");
    grid_ = liggfoam::UniformGrid
    {
        g.get<label>("nx"), g.get<label>("ny"),
        g.get<scalar>("x0"), g.get<scalar>("x1"),
        g.get<scalar>("y0"), g.get<scalar>("y1"),
        // a periodic riser: the top row's neighbour is the bottom row
        g.get<bool>("periodic")
    };
    if (grid_.nx < 1 || grid_.ny < 1 || grid_.x1 <= grid_.x0 || grid_.y1 <= grid_.y0)
    {
        FatalIOErrorInFunction(g)
            << "grid needs nx, ny >= 1 and x1 > x0, y1 > y0" << exit(FatalIOError);
    }
    if (thickness_ <= 0 || epsMin_ <= 0 || epsMin_ >= 1)
    {
        FatalIOErrorInFunction(dict)
            << "thickness must be > 0 and epsMin in (0, 1), got thickness "
            << thickness_ << ", epsMin " << epsMin_ << exit(FatalIOError);
    }
    checkMesh();

    const word weights = dict.get<word>("couplingWeights");
    weights_ = couplingWeights::New(weights, grid_);
    const word continuity = dict.get<word>("continuityVolume");
    if (continuity == "conserving") conservingVolume_ = true;
    else if (continuity == "mapped") conservingVolume_ = false;
    else
    {
        FatalIOErrorInFunction(dict)
            << "continuityVolume must be conserving or mapped, got " << continuity
            << exit(FatalIOError);
    }
    if (rampSteps_ < 0)
    {
        FatalIOErrorInFunction(dict)
            << "volumeRampSteps must be >= 0 (0: a volume comes and goes at once), got "
            << rampSteps_ << exit(FatalIOError);
    }

    const word source = readParticleSource(dict.subDict("particles"));

    Info<< "couplingCloud: grid " << grid_.nx << " x " << grid_.ny
        << ", thickness " << thickness_ << ", epsMin " << epsMin_
        << ", particles from " << source << ", couplingWeights " << weights
        << ", volumeRampSteps " << rampSteps_ << ", continuityVolume " << continuity
        << nl << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::word Foam::couplingCloud::readParticleSource(const dictionary& p)
{
    // Standalone runs: no particles, one fixed file, or a series of files
    // named by their time (a recorded DEM run replayed).
    const word source = p.get<word>("source");
    if (source == "none")
    {
        mode_ = sourceMode::none;
    }
    else if (source == "file")
    {
        mode_ = sourceMode::file;
        file_ = p.get<fileName>("file");
        file_.expand();
        if (!file_.isAbsolute()) file_ = mesh_.time().path()/file_;
        readParticles(file_);
    }
    else if (source == "series")
    {
        mode_ = sourceMode::series;
        fileName dir = p.get<fileName>("directory");
        dir.expand();
        if (!dir.isAbsolute()) dir = mesh_.time().path()/dir;
        const fileNameList names = readDir(dir, fileName::FILE);
        DynamicList<Tuple2<scalar, fileName>> entries;
        for (const fileName& n : names)
        {
            scalar t;
            if (readScalar(n, t)) entries.append({t, dir/n});  // the whole name: "1.5e-05" has a dot
        }
        if (entries.empty())
        {
            FatalIOErrorInFunction(p)
                << "no particle files named by their time in " << dir
                << exit(FatalIOError);
        }
        Foam::sort(entries, [](const Tuple2<scalar, fileName>& a, const Tuple2<scalar, fileName>& b)
        { return a.first() < b.first(); });
        seriesTimes_.setSize(entries.size());
        seriesFiles_.setSize(entries.size());
        forAll(entries, k)
        {
            seriesTimes_[k] = entries[k].first();
            seriesFiles_[k] = entries[k].second();
        }
    }
    else
    {
        FatalIOErrorInFunction(p)
            << "particles.source must be none, file or series, got " << source
            << exit(FatalIOError);
    }
    return source;
}



void Foam::couplingCloud::checkMesh()
{
    // The PAF and the interpolation work on the uniform grid: every cell of
    // the mesh (on any rank) must be one cell of it, and together they must
    // be all of them.
    const label n = grid_.nx*grid_.ny;
    if (returnReduce(mesh_.nCells(), sumOp<label>()) != n)
    {
        FatalErrorInFunction
            << "mesh has " << returnReduce(mesh_.nCells(), sumOp<label>())
            << " cells, the grid of constant/couplingProperties " << n << exit(FatalError);
    }
    const scalar tol = 1e-6*std::min(grid_.dx(), grid_.dy());
    globalCell_.setSize(mesh_.nCells());
    forAll(mesh_.C(), celli)
    {
        const point& c = mesh_.C()[celli];
        const label g = grid_.cell_of(c.x(), c.y());
        const label i = g % grid_.nx, j = g / grid_.nx;
        if
        (
            mag(c.x() - (grid_.x0 + (i + 0.5)*grid_.dx())) > tol
         || mag(c.y() - (grid_.y0 + (j + 0.5)*grid_.dy())) > tol
        )
        {
            FatalErrorInFunction
                << "cell " << celli << " at " << c << " is not a cell centre of the "
                << "uniform grid: the mesh must be the riser's blockMesh" << exit(FatalError);
        }
        globalCell_[celli] = g;
    }
}


void Foam::couplingCloud::readParticles(const fileName& path)
{
    std::ifstream in(path);
    if (!in)
    {
        FatalErrorInFunction << "cannot read particle file " << path << exit(FatalError);
    }
    x_.clear(); y_.clear(); radius_.clear(); force_.clear();
    std::string line;
    label lineNo = 0;
    while (std::getline(in, line))
    {
        ++lineNo;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream row(line);
        double v[6];
        int n = 0;
        while (n < 6 && row >> v[n]) ++n;
        if (n == 0) continue;
        if ((n != 3 && n != 6) || !(v[2] > 0))
        {
            FatalErrorInFunction
                << path << ":" << lineNo << ": expected 'x y radius [fx fy fz]' with radius > 0"
                << exit(FatalError);
        }
        x_.push_back(v[0]);
        y_.push_back(v[1]);
        radius_.push_back(v[2]);
        for (int c = 0; c < 3; ++c) force_.push_back(n == 6 ? v[3 + c] : 0.0);
    }
    velocity_.assign(force_.size(), 0.0);  // particles from a file are at rest
    setStencils();
}


bool Foam::couplingCloud::update(scalar time)
{
    if (mode_ != sourceMode::series) return false;
    // The latest file whose time is not after `time` (with round-off room).
    const scalar slack = 1e-9*mesh_.time().deltaTValue();
    label pick = -1;
    forAll(seriesTimes_, k)
    {
        if (seriesTimes_[k] <= time + slack) pick = k;
    }
    if (pick < 0)
    {
        FatalErrorInFunction
            << "no particle file at or before t = " << time << "; the first is "
            << seriesFiles_[0] << exit(FatalError);
    }
    if (pick == loaded_) return false;
    readParticles(seriesFiles_[pick]);
    loaded_ = pick;
    return true;
}


void Foam::couplingCloud::setParticles
(
    size_t n,
    const double* x,
    const double* y,
    size_t stride,
    const double* radius,
    const double* force,
    const int64_t* ids,
    const double* velocity
)
{
    // The previous exchange's particles, before they are replaced: those
    // gone from this one start fading out where they were.
    if (ids) trackIds(n, ids);
    // Sizes kept from the previous exchange: no allocation
    x_.resize(n);
    y_.resize(n);
    for (size_t p = 0; p < n; ++p)
    {
        x_[p] = x[stride*p];
        y_[p] = y[stride*p];
    }
    radius_.assign(radius, radius + n);
    force_.assign(force, force + 3*n);
    if (velocity) velocity_.assign(velocity, velocity + 3*n);
    else velocity_.assign(3*n, 0.0);
    setStencils();
}


Foam::scalar Foam::couplingCloud::rampIn(label age) const
{
    if (age >= rampSteps_) return 1.0;
    return 0.5*(1.0 - std::cos(constant::mathematical::pi*scalar(age)/scalar(rampSteps_)));
}


void Foam::couplingCloud::trackIds(size_t n, const int64_t* ids)
{
    // Ids increase in every frame (PROTOCOL.md): one merge walk pairs this
    // exchange's particles with the previous one's.
    std::vector<label> age(n, rampSteps_);
    // Fading particles age by one exchange; gone once faded out.
    size_t kept = 0;
    for (size_t k = 0; k < fadingAge_.size(); ++k)
    {
        if (fadingAge_[k] + 1 >= rampSteps_) continue;
        fadingAge_[kept] = fadingAge_[k] + 1;
        for (int c = 0; c < 3; ++c) fading_[3*kept + c] = fading_[3*k + c];
        ++kept;
    }
    fadingAge_.resize(kept);
    fading_.resize(3*kept);
    if (haveIds_)
    {
        // A particle of the previous exchange gone from this one fades from
        // where it was (with one step or none there is nothing to fade).
        auto startFading = [this](size_t old)
        {
            if (rampSteps_ <= 1) return;
            fading_.insert(fading_.end(), {x_[old], y_[old], radius_[old]});
            fadingAge_.push_back(1);
        };
        size_t old = 0;
        for (size_t p = 0; p < n; ++p)
        {
            while (old < ids_.size() && ids_[old] < ids[p])
            {
                startFading(old++);
            }
            if (old < ids_.size() && ids_[old] == ids[p])
            {
                age[p] = std::min(age_[old] + 1, rampSteps_);
                ++old;
            }
            else
            {
                age[p] = 0;  // new: its volume comes in from zero
            }
        }
        while (old < ids_.size())
        {
            startFading(old++);
        }
    }
    ids_.assign(ids, ids + n);
    age_.swap(age);
    haveIds_ = true;
}


Foam::label Foam::couplingCloud::rampingIn() const
{
    label n = 0;
    for (const label a : age_) n += a < rampSteps_;
    return n;
}


void Foam::couplingCloud::writeRampState(const fileName& timePath) const
{
    // Every particle of the exchange (those removed before the next one
    // start fading from where they are) and every fading one.
    if (!haveIds_) return;
    mkDir(timePath);
    std::ofstream out(timePath/"couplingRamp");
    out.precision(17);
    out << "# pcddFoam volume ramps after this time's exchange: volumeRampSteps, particles, fading;"
        << " then 'id age x y radius' per particle and 'x y radius age' per fading one\n"
        << rampSteps_ << ' ' << ids_.size() << ' ' << fadingAge_.size() << '\n';
    for (size_t p = 0; p < ids_.size(); ++p)
    {
        out << ids_[p] << ' ' << age_[p] << ' ' << x_[p] << ' ' << y_[p] << ' ' << radius_[p] << '\n';
    }
    for (size_t k = 0; k < fadingAge_.size(); ++k)
    {
        out << fading_[3*k] << ' ' << fading_[3*k + 1] << ' ' << fading_[3*k + 2]
            << ' ' << fadingAge_[k] << '\n';
    }
    if (!out)
    {
        FatalErrorInFunction << "cannot write " << timePath/"couplingRamp" << exit(FatalError);
    }
}


bool Foam::couplingCloud::readRampState(const fileName& timePath)
{
    // A run continued from a time folder: its particles and ramps as the
    // uninterrupted run had them after that time's exchange.
    const fileName path(timePath/"couplingRamp");
    std::ifstream in(path);
    if (!in) return false;
    std::string line;
    std::getline(in, line);
    label steps = -1;
    size_t n = 0, nFading = 0;
    in >> steps >> n >> nFading;
    if (!in || steps != rampSteps_)
    {
        FatalErrorInFunction
            << path << " was written with volumeRampSteps " << steps
            << ", this run has " << rampSteps_ << exit(FatalError);
    }
    ids_.resize(n);
    age_.resize(n);
    x_.resize(n);
    y_.resize(n);
    radius_.resize(n);
    for (size_t p = 0; p < n; ++p)
    {
        in >> ids_[p] >> age_[p] >> x_[p] >> y_[p] >> radius_[p];
    }
    fading_.resize(3*nFading);
    fadingAge_.resize(nFading);
    for (size_t k = 0; k < nFading; ++k)
    {
        in >> fading_[3*k] >> fading_[3*k + 1] >> fading_[3*k + 2] >> fadingAge_[k];
    }
    if (!in)
    {
        FatalErrorInFunction << "cannot read " << path << ": cut short?" << exit(FatalError);
    }
    force_.assign(3*n, 0.0);
    haveIds_ = true;
    setStencils();
    return true;
}


void Foam::couplingCloud::setStencils()
{
    // The cells each particle exchanges with and their weights, once per
    // exchange: the source and the gas at the particle use the same ones.
    const size_t n = x_.size();
    stencilCell_.assign(kStencil*n, 0);
    stencilWeight_.assign(kStencil*n, 0.0);
    for (size_t p = 0; p < n; ++p)
    {
        weights_->stencil(x_[p], y_[p], &stencilCell_[kStencil*p], &stencilWeight_[kStencil*p]);
    }
}


void Foam::couplingCloud::setVoidage(volScalarField& eps2D, volScalarField& eps) const
{
    std::vector<double> solid(grid_.nx*grid_.ny, 0.0);
    const bool ramps = haveIds_ && rampSteps_ > 0 && age_.size() == x_.size();
    for (size_t p = 0; p < x_.size(); ++p)
    {
        const scalar weight = ramps ? rampIn(age_[p]) : 1.0;
        if (weight > 0) liggfoam::add_disc(grid_, x_[p], y_[p], radius_[p], solid, weight);
    }
    for (size_t k = 0; k < fadingAge_.size(); ++k)
    {
        liggfoam::add_disc
        (
            grid_, fading_[3*k], fading_[3*k + 1], fading_[3*k + 2], solid,
            rampIn(rampSteps_ - fadingAge_[k])
        );
    }
    scalarField& e2 = eps2D.primitiveFieldRef();
    scalarField& e3 = eps.primitiveFieldRef();
    forAll(e2, celli)
    {
        e2[celli] = 1.0 - solid[globalCell_[celli]];
        e3[celli] = liggfoam::eps3d_from_eps2d(e2[celli], epsMin_);
    }
    eps2D.correctBoundaryConditions();
    eps.correctBoundaryConditions();
}


Foam::scalar Foam::couplingCloud::setVolumeRate
(
    const volScalarField& eps2D,
    const volScalarField& eps,
    volScalarField& rate
) const
{
    // The 2D-to-3D mapping is not linear in the solid area, so particles
    // that only move (none in, none out) change sum (1 - eps) V: a disc
    // going from a dense cell to a dilute one frees more gas volume in the
    // first than it takes in the second. Incompressible, the gas pushes that
    // volume through the outlet within the step (the outlet flux swings by
    // tens of per cent of the inlet's in the study's riser). Conserving, a
    // cell's rate is its change of solid area fraction times the riser's
    // mapped solid per area fraction: local, linear in the discs (a moving
    // disc's two changes cancel), and in the mapped measure overall.
    rate = fvc::ddt(eps);
    if (!conservingVolume_) return 0;
    const scalarField& V = mesh_.V();
    const scalarField& e2 = eps2D.primitiveField();
    const scalarField& e2Old = eps2D.oldTime().primitiveField();
    const scalar linear = gSum((2.0 - e2 - e2Old)*V);
    if (linear <= 0) return 0;
    const scalar mappedPerLinear =
        gSum((2.0 - eps.primitiveField() - eps.oldTime().primitiveField())*V)/linear;
    const scalar mappedRate = gSum(rate.primitiveField()*V);
    rate = mappedPerLinear*fvc::ddt(eps2D);
    return mappedRate - gSum(rate.primitiveField()*V);
}


void Foam::couplingCloud::setSource(volVectorField& Fp) const
{
    vectorField global(grid_.nx*grid_.ny, Zero);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        addToCells(p, vector(force_[3*p], force_[3*p + 1], force_[3*p + 2]), global);
    }
    vectorField& f = Fp.primitiveFieldRef();
    forAll(f, celli)
    {
        f[celli] = global[globalCell_[celli]];
    }
    Fp.correctBoundaryConditions();
}


void Foam::couplingCloud::setDragCoefficient(volScalarField& K, const volVectorField& U) const
{
    // The gas then feels -Fp - K (U - U^n): the momentum of the explicit
    // scheme once an exchange has converged, but stable however dense a
    // cell is (the explicit one needs dt K / (rho_g eps) below about 1).
    const vectorField uCells(globalCells(U));
    scalarField global(grid_.nx*grid_.ny, 0.0);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        const vector slip
        (
            atParticle<vector>(p, uCells) - vector(velocity_[3*p], velocity_[3*p + 1], velocity_[3*p + 2])
        );
        const vector f(force_[3*p], force_[3*p + 1], force_[3*p + 2]);
        const scalar slip2 = magSqr(slip);
        const scalar beta = slip2 > VSMALL ? max(f & slip, scalar(0))/slip2 : 0;
        if (beta != 0) addToCells(p, beta, global);
    }
    scalarField& k = K.primitiveFieldRef();
    forAll(k, celli)
    {
        k[celli] = global[globalCell_[celli]];
    }
    K.correctBoundaryConditions();
}


Foam::vector Foam::couplingCloud::totalForce() const
{
    vector sum(Zero);
    for (size_t p = 0; p < x_.size(); ++p)
    {
        sum += vector(force_[3*p], force_[3*p + 1], force_[3*p + 2]);
    }
    return sum;
}


std::vector<double> Foam::couplingCloud::globalPorosity(const volScalarField& eps) const
{
    scalarField global(grid_.nx*grid_.ny, 0.0);
    forAll(eps, celli)
    {
        global[globalCell_[celli]] = eps[celli];
    }
    Pstream::listCombineGather(global, plusEqOp<scalar>());
    Pstream::listCombineScatter(global);
    return std::vector<double>(global.begin(), global.end());
}


void Foam::couplingCloud::interpolate
(
    const volVectorField& U,
    const volVectorField& gradP,
    const volScalarField& eps,
    double* Up,
    double* gradPp,
    double* epsCell,
    double* epsField
) const
{
    const std::vector<double> porosity = globalPorosity(eps);
    const size_t n = x_.size();
    // The transpose of setSource: the same cells, the same weights.
    const vectorField uCells(globalCells(U)), gCells(globalCells(gradP));
    for (size_t p = 0; p < n; ++p)
    {
        const vector u(atParticle<vector>(p, uCells)), g(atParticle<vector>(p, gCells));
        const scalar e = atParticle<scalar>(p, porosity);
        for (direction c = 0; c < 3; ++c)
        {
            Up[3*p + c] = u[c];
            gradPp[3*p + c] = g[c];
        }
        epsCell[p] = e;
    }
    if (epsField) std::copy(porosity.begin(), porosity.end(), epsField);
}


Foam::vectorField Foam::couplingCloud::globalCells(const volVectorField& field) const
{
    vectorField global(grid_.nx*grid_.ny, Zero);
    forAll(field, celli)
    {
        global[globalCell_[celli]] = field[celli];
    }
    if (Pstream::parRun())
    {
        Pstream::listCombineGather(global, plusEqOp<vector>());
        Pstream::listCombineScatter(global);
    }
    return global;
}


void Foam::couplingCloud::writeParticleGas
(
    const fileName& path,
    const volVectorField& U,
    const volVectorField& gradP,
    const volScalarField& eps
) const
{
    std::vector<double> Up(3*x_.size()), gradPp(3*x_.size()), epsCell(x_.size());
    interpolate(U, gradP, eps, Up.data(), gradPp.data(), epsCell.data());
    if (!Pstream::master()) return;
    std::ofstream out(path);
    out.precision(17);
    out << "# gas at the particles: x y Ux Uy Uz dpdx dpdy dpdz [Pa/m] epsCell\n";
    for (size_t p = 0; p < x_.size(); ++p)
    {
        out << x_[p] << ' ' << y_[p];
        for (int c = 0; c < 3; ++c) out << ' ' << Up[3*p + c];
        for (int c = 0; c < 3; ++c) out << ' ' << gradPp[3*p + c];
        out << ' ' << epsCell[p] << '\n';
    }
}


// ************************************************************************* //
