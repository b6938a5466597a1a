/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::couplingCloud

Description
    The particles as the gas solver sees them: positions, radii and the force
    the gas exerts on each (drag), and what is computed from them each CFD
    step:

    - the PAF voidage of every cell (SPEC.md 3.1): exact disc-cell areas,
      eps2D = 1 - solid area fraction, eps = eps3D bounded below by epsMin;
    - the momentum source Fp [N/m3]: each particle's force into the cell
      holding its centre, divided by the cell volume dx dy thickness;
    - the gas velocity and pressure gradient at every particle, bilinear in
      the nodes formed by the cell centres and the boundary faces (so the
      wall's no-slip value holds at the wall), and the cell porosity.

    Standalone, the particles come from files named in
    constant/couplingProperties: one fixed file, or a series of files named
    by their time (the latest one not after the current time is used), so a
    recorded DEM run can be replayed. Each line: x y radius [fx fy fz].

\*---------------------------------------------------------------------------*/

#ifndef couplingCloud_H
#define couplingCloud_H

#include "fvCFD.H"

#include <string>
#include <vector>

#include "liggfoam/disc_area.h"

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

    // Per particle: x, y, radius, force (fx fy fz); the same on every rank
    std::vector<double> x_, y_, radius_, force_;

    //- Grid index (i + nx j) of every local cell (the mesh may be decomposed)
    labelList globalCell_;

    void checkMesh();
    void readParticles(const fileName& path);

public:

    couplingCloud(const fvMesh& mesh, const dictionary& dict);

    //- Load the particles for this time (standalone); true if they changed
    bool update(scalar time);

    //- Set the particles (coupled: from the DEM side's frame, read in
    //  place): n positions x[stride p], y[stride p], radii, forces (3 each)
    void setParticles
    (
        size_t n,
        const double* x,
        const double* y,
        size_t stride,
        const double* radius,
        const double* force
    );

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

    //- Particle force per unit volume of every cell [N/m3]
    void setSource(volVectorField& Fp) const;

    //- Sum of the particle forces [N]
    vector totalForce() const;

    //- Bilinear values at the particles: velocity (boundary values at the
    //  walls, inlet and outlet) and pressure gradient [Pa/m], the porosity
    //  of each particle's cell and (if asked) of every grid cell, written to
    //  arrays of 3 size(), 3 size(), size() and nx ny values. Collective.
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
