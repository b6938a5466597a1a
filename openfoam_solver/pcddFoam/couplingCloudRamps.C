/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    couplingCloud: The volume ramps of fed and removed particles, and their restart file
    (couplingRamp in a time folder).

\*---------------------------------------------------------------------------*/

#include "couplingCloud.H"

#include "liggfoam/tensor_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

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


// ************************************************************************* //
