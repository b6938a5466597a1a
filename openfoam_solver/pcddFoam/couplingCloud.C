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


// ************************************************************************* //
