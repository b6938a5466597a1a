/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::porosityProbes

Description
    Porosity probes across the riser at one height (physics.md 4): a row of
    equal bins spanning the width, each the exact PAF eps_3D of the
    particles in it (unbounded: these are for reporting, not for the gas
    model). With 20 bins, the bin centres are r = -0.95, -0.85, ..., 0.95,
    r = (x - D/2)/(D/2), so the study's probes at r = +-0.95 and +-0.05 are
    columns of the table and the time-averaged row is the radial profile.

    Read from the optional probes sub-dictionary of couplingProperties:

        probes
        {
            height  0.015125;   // centre of the row [m]
            window  0.00025;    // height of the row [m] (default: one cell)
            bins    20;
            every   10;         // CFD steps between rows (0: off)
        }

    Written by the master to postProcessing/porosityProbes.csv while the run
    goes: time, then one column per bin. An existing file is appended to
    (a continued run), never truncated.

\*---------------------------------------------------------------------------*/

#ifndef porosityProbes_H
#define porosityProbes_H

#include "fvCFD.H"

#include <fstream>
#include <memory>

#include "liggfoam/disc_area.h"

namespace Foam
{

class couplingCloud;

class porosityProbes
{
    liggfoam::UniformGrid row_;
    label every_;
    std::unique_ptr<std::ofstream> out_;

public:

    //- Off (active() false) without a probes entry or with every 0
    porosityProbes(const Time& runTime, const dictionary& dict, const couplingCloud& cloud);

    bool active() const { return every_ > 0; }

    //- Called once per CFD step with the time of the particle positions and
    //  its CFD step number: writes a row when the step is a multiple of 'every'
    void sample(const couplingCloud& cloud, scalar time, label step);
};

}

#endif
