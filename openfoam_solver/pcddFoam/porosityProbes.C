#include "porosityProbes.H"
#include "couplingCloud.H"
#include "postProcessingTable.H"

#include <iomanip>
#include <vector>

Foam::porosityProbes::porosityProbes
(
    const Time& runTime,
    const dictionary& dict,
    const couplingCloud& cloud
)
:
    row_{1, 1, 0, 1, 0, 1},
    every_(0)
{
    if (!dict.found("probes")) return;

    const dictionary& p = dict.subDict("probes");
    const liggfoam::UniformGrid& g = cloud.grid();
    const scalar height = p.get<scalar>("height");
    const scalar window = p.getOrDefault<scalar>("window", g.dy());
    const label bins = p.get<label>("bins");
    every_ = p.get<label>("every");
    if (every_ == 0) return;  // off
    if (bins < 1 || every_ < 0 || window <= 0 || height - window/2 < g.y0 || height + window/2 > g.y1)
    {
        FatalIOErrorInFunction(p)
            << "probes need bins >= 1, every >= 0 (0: off), window > 0 and the row ["
            << height - window/2 << ", " << height + window/2 << "] inside the grid ["
            << g.y0 << ", " << g.y1 << "]" << exit(FatalIOError);
    }
    row_ = liggfoam::UniformGrid{int(bins), 1, g.x0, g.x1, height - window/2, height + window/2};

    if (Pstream::master())
    {
        bool fresh = false;
        out_ = openPostProcessingTable(runTime, "porosityProbes.csv", fresh);
        if (fresh)
        {
            *out_ << "# eps_3D (exact PAF, unbounded) in " << bins << " bins across the riser, height "
                << height << " m, window " << window << " m; r = (x - D/2)/(D/2) of the bin centre\n";
            *out_ << "time";
            for (label i = 0; i < bins; ++i)
            {
                *out_ << ",r=" << std::setprecision(6) << (2.0*(i + 0.5)/bins - 1.0);
            }
            *out_ << '\n';
        }
        Info<< "porosityProbes: " << bins << " bins at height " << height
            << " every " << every_ << " steps, to " << runTime.path()/"postProcessing"/"porosityProbes.csv"
            << nl << endl;
    }
}


void Foam::porosityProbes::sample(const couplingCloud& cloud, scalar time, label step)
{
    if (!active() || step % every_ != 0 || !Pstream::master()) return;

    // Every rank holds all particles; the master alone writes.
    std::vector<double> solid(row_.nx, 0.0);
    const std::vector<double>& x = cloud.x();
    const std::vector<double>& y = cloud.y();
    const std::vector<double>& r = cloud.radius();
    for (size_t p = 0; p < x.size(); ++p)
    {
        if (std::abs(y[p] - 0.5*(row_.y0 + row_.y1)) < 0.5*(row_.y1 - row_.y0) + r[p])
        {
            liggfoam::add_disc(row_, x[p], y[p], r[p], solid);
        }
    }
    *out_ << std::setprecision(10) << time;
    for (const double s : solid)
    {
        *out_ << ',' << liggfoam::eps3d_from_eps2d(1.0 - s, 0.0);
    }
    *out_ << '\n';
    out_->flush();  // readable while the run goes
}
