/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::stepLog

Description
    The solver's output of a time step. Every step adds a row to
    postProcessing/gasSteps.csv: its time, the riser's pressure drop, the
    gas volume flows in and out, their imbalance and the mapping's source,
    the largest Courant number and, in a periodic riser, the mean-flow
    drive's state. The log
    gets a step's whole block (the time, the Courant number, PIMPLE's
    iterations, the linear solvers' residuals, the volume balance, the
    momentum exchanged, the execution time) on the run's first step and
    every logEvery steps, or every writeInterval steps (each write of the
    gas fields) when logEvery is 0 (controlDict). A coupled run's log so
    stays a few MB where a block a step made it hundreds; the table keeps
    every step for the checks that average over them.

    Between those steps the log is quiet: OpenFOAM's message streams are
    off (the errors that stop a run are printed all the same; speak()
    turns them back on before a guard explains itself). An existing table
    is appended to (a continued run), never truncated.

\*---------------------------------------------------------------------------*/

#ifndef stepLog_H
#define stepLog_H

#include "Time.H"

#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace Foam
{

class stepLog
{
    const Time& runTime_;
    label every_;
    std::vector<std::string> columns_;
    std::vector<scalar> row_;
    std::unique_ptr<std::ofstream> table_;
    bool whole_ = true;
    bool first_ = true;
    int level_;  // messageStream::level when speaking

public:

    //- The table's columns after the time: the balance's, and the drive's
    //  if `periodic`
    stepLog(const Time& runTime, bool periodic);

    ~stepLog();

    //- Before the step is taken (its Courant number is printed first):
    //  whether its block goes to the log; quiet until endStep if not
    void beginStep();

    //- Whether the current step's block goes to the log
    bool whole() const { return whole_; }

    //- A value of the step's row (a column the constructor named)
    void set(const std::string& column, scalar value);

    //- The step's row to the table (unset values empty); the log speaks again
    void endStep();

    //- The log speaks again (a guard's message, the run's end)
    void speak();
};

}

#endif
