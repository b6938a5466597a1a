/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::couplingCloud

Description
    The particles as the gas solver sees them: positions, radii and the force
    the gas exerts on each (drag), and what is computed from them each CFD
    step:

    - the PAF voidage of every cell (physics.md 3.1): exact disc-cell areas,
      eps2D = 1 - solid area fraction, eps = eps3D bounded below by epsMin;
    - the momentum source Fp [N/m3] and the gas at every particle (velocity,
      pressure gradient, porosity), with the same cell weights both ways
      (couplingWeights, a family of its own: couplingWeights/);
    - a particle that appears (fed) or disappears (removed at the outlet)
      brings its volume into the voidage, or takes it out, over
      volumeRampSteps exchanges (a half cosine), so that it is no volume
      pulse in the continuity equation; its force acts whole at once;
    - the continuity equation's d(eps)/dt (continuityVolume): "conserving"
      (default) lets the gas volume of the riser change only by the solid
      coming in or going out, since the 2D-to-3D mapping, not linear in the
      solid area, makes particles that only move change sum (1 - eps) V and
      the gas would be pushed through the outlet within the step: a cell's
      rate is its d(eps2D)/dt times the riser's mapped solid volume per
      solid area fraction volume (linear in the discs, so a moving disc's
      changes cancel); "mapped" keeps d(eps)/dt of eps as it is.

    Standalone, the particles come from files named in
    constant/couplingProperties: one fixed file, or a series of files named
    by their time (the latest one not after the current time is used), so a
    recorded DEM run can be replayed. Each line: x y radius [fx fy fz].

\*---------------------------------------------------------------------------*/

#ifndef couplingCloud_H
#define couplingCloud_H

#include "fvCFD.H"

#include <cstdint>
#include <string>
#include <vector>

#include "liggfoam/disc_area.h"

#include "couplingWeights.H"

namespace Foam
{

class couplingCloud
{
public:

    enum class sourceMode { none, file, series };

private:

    const fvMesh& mesh_;
    liggfoam::UniformGrid grid_;
    scalar thickness_;
    scalar epsMin_;
    sourceMode mode_;
    fileName file_;
    List<scalar> seriesTimes_;
    List<fileName> seriesFiles_;
    label loaded_;              // index of the series file in use, -1 none

    autoPtr<couplingWeights> weights_;  // the cells and weights of a particle
    label rampSteps_;           // exchanges over which a volume comes or goes

    // continuityVolume conserving (default): the continuity equation's
    // d(eps)/dt changes the gas volume only by the solid coming in or going
    // out (setVolumeRate); mapped: d(eps)/dt of the 3D porosity as it is
    bool conservingVolume_;


    // Per particle: x, y, radius, force (fx fy fz); the same on every rank
    std::vector<double> x_, y_, radius_, force_, velocity_;

    // Coupled runs: the ids of the particles (increasing), the exchanges
    // since each appeared (capped at rampSteps_) and the particles removed
    // whose volume is still going out (x y radius and exchanges since).
    std::vector<int64_t> ids_;
    std::vector<label> age_;
    std::vector<double> fading_;      // x, y, radius per fading particle
    std::vector<label> fadingAge_;
    bool haveIds_;                    // ids_ holds the previous exchange's

    // Cells and weights of every particle, kStencil each (unused: weight 0)
    static constexpr int kStencil = couplingWeights::kStencil;
    std::vector<label> stencilCell_;
    std::vector<double> stencilWeight_;

    //- Grid index (i + nx j) of every local cell (the mesh may be decomposed)
    labelList globalCell_;

    void checkMesh();
    //- The standalone particles of constant/couplingProperties' particles
    //  (none, file or series); returns the source's name
    word readParticleSource(const dictionary& p);
    void readParticles(const fileName& path);
    void setStencils();

    //- A cell field (whole grid, any indexable container) at particle p:
    //  its stencil's weighted sum
    template<class Type, class Cells>
    Type atParticle(size_t p, const Cells& cells) const
    {
        Type sum(Zero);
        for (int k = 0; k < kStencil; ++k)
        {
            const double w = stencilWeight_[kStencil*p + k];
            if (w != 0) sum += w*cells[stencilCell_[kStencil*p + k]];
        }
        return sum;
    }

    //- Particle p's value per cell volume into its stencil's cells (whole
    //  grid): the transpose of atParticle
    template<class Type>
    void addToCells(size_t p, const Type& value, List<Type>& cells) const
    {
        const scalar perVolume = 1.0/cellVolume();
        for (int k = 0; k < kStencil; ++k)
        {
            const double w = stencilWeight_[kStencil*p + k];
            if (w != 0) cells[stencilCell_[kStencil*p + k]] += (w*perVolume)*value;
        }
    }
    void trackIds(size_t n, const int64_t* ids);

    //- Volume weight of a particle that appeared `age` exchanges ago
    scalar rampIn(label age) const;

public:

    couplingCloud(const fvMesh& mesh, const dictionary& dict);

    //- Load the particles for this time (standalone); true if they changed
    bool update(scalar time);

    //- Set the particles (coupled: from the DEM side's frame, read in
    //  place): n positions x[stride p], y[stride p], radii, forces (3 each),
    //  their ids (increasing; nullptr: every volume counts whole) and
    //  velocities (3 each; nullptr: at rest)
    void setParticles
    (
        size_t n,
        const double* x,
        const double* y,
        size_t stride,
        const double* radius,
        const double* force,
        const int64_t* ids = nullptr,
        const double* velocity = nullptr
    );

    //- The volume ramps (every particle's id, age and place, the fading
    //  ones) in a time folder (couplingRamp), so that a run continued from
    //  it goes on with them; read: false if the folder has none
    void writeRampState(const fileName& timePath) const;
    bool readRampState(const fileName& timePath);

    //- Particles whose volume is still coming in, and going out
    label rampingIn() const;
    label fadingOut() const { return label(fadingAge_.size()); }

    label size() const { return label(x_.size()); }
    const std::vector<double>& x() const { return x_; }
    const std::vector<double>& y() const { return y_; }
    const std::vector<double>& radius() const { return radius_; }
    sourceMode mode() const { return mode_; }
    const liggfoam::UniformGrid& grid() const { return grid_; }
    scalar cellVolume() const { return grid_.dx()*grid_.dy()*thickness_; }
    scalar thickness() const { return thickness_; }

    //- PAF voidage: eps2D and the bounded eps3D of every cell
    void setVoidage(volScalarField& eps2D, volScalarField& eps) const;

    //- The continuity equation's d(eps)/dt of this step into rate; returns
    //  how much more gas volume rate [m3/s] the mapped d(eps)/dt would have
    //  made (mapped: 0)
    scalar setVolumeRate
    (
        const volScalarField& eps2D,
        const volScalarField& eps,
        volScalarField& rate
    ) const;

    //- Particle force per unit volume of every cell [N/m3]
    void setSource(volVectorField& Fp) const;

    //- The particles' drag linearised per cell, K = sum_p w beta_p / V
    //  [kg/m3/s], beta_p = max(F_p . s_p, 0) / |s_p|^2 with s_p the slip
    //  between the gas at the particle (U, the same weights) and its
    //  velocity: the implicit part of the semi-implicit momentum exchange
    void setDragCoefficient(volScalarField& K, const volVectorField& U) const;

    //- Sum of the particle forces [N]
    vector totalForce() const;

    //- The gas at the particles with the weights of the source: velocity,
    //  pressure gradient [Pa/m] and porosity, and (if asked) the porosity of
    //  every grid cell, written to arrays of 3 size(), 3 size(), size() and
    //  nx ny values. Collective.
    void interpolate
    (
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps,
        double* Up,
        double* gradPp,
        double* epsCell,
        double* epsField = nullptr
    ) const;

    //- The cell values of a field on the whole grid, x index fastest
    vectorField globalCells(const volVectorField& field) const;

    //- The porosity of every grid cell, x index fastest (all ranks' cells)
    std::vector<double> globalPorosity(const volScalarField& eps) const;

    //- Write x y U gradP eps per particle (a plain table) to path
    void writeParticleGas
    (
        const fileName& path,
        const volVectorField& U,
        const volVectorField& gradP,
        const volScalarField& eps
    ) const;
};

}

#endif
