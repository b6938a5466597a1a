/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Description
    A table the solver writes while the run goes, postProcessing/NAME of the
    case: opened by the master to append (a continued run adds to it, never
    truncates it); `fresh` says whether it is new (its header to write).

\*---------------------------------------------------------------------------*/

#ifndef postProcessingTable_H
#define postProcessingTable_H

#include "Time.H"
#include "OSspecific.H"

#include <fstream>
#include <memory>

namespace Foam
{

inline std::unique_ptr<std::ofstream> openPostProcessingTable(const Time& runTime, const word& name, bool& fresh)
{
    const fileName dir = runTime.path()/"postProcessing";
    mkDir(dir);
    const fileName path = dir/name;
    fresh = !isFile(path);
    std::unique_ptr<std::ofstream> table(new std::ofstream(path, std::ios::app));
    if (!table->good())
    {
        FatalErrorInFunction << "cannot open " << path << exit(FatalError);
    }
    return table;
}

}

#endif
