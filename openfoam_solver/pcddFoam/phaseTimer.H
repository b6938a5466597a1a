/*---------------------------------------------------------------------------*\
    pcddFoam: part of liggfoam

Class
    Foam::phaseTimer

Description
    Wall time of the phases of a coupled or standalone run (receive, PAF and
    source, gas solve, writing, gas at the particles, send), summed over the
    run and printed at its end as one line

        pcddFoam timing: receive 1.2 s, particles 0.3 s, ... (N steps)

    so that a run can say where its time goes.

\*---------------------------------------------------------------------------*/

#ifndef phaseTimer_H
#define phaseTimer_H

#include "messageStream.H"

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace Foam
{

class phaseTimer
{
    using clock = std::chrono::steady_clock;

    std::vector<std::pair<std::string, double>> phases_;
    clock::time_point start_;
    label current_;
    label steps_;

public:

    explicit phaseTimer(std::vector<std::string> names)
    :
        start_(clock::now()),
        current_(-1),
        steps_(0)
    {
        for (auto& n : names) phases_.emplace_back(std::move(n), 0.0);
    }

    //- End the running phase (if any) and start phase k
    void start(label k)
    {
        stop();
        current_ = k;
        start_ = clock::now();
    }

    void stop()
    {
        if (current_ >= 0)
        {
            phases_[current_].second += std::chrono::duration<double>(clock::now() - start_).count();
            current_ = -1;
        }
    }

    void countStep() { ++steps_; }

    void report() const
    {
        Info<< "pcddFoam timing:";
        for (size_t k = 0; k < phases_.size(); ++k)
        {
            Info<< (k ? ", " : " ") << phases_[k].first.c_str() << ' ' << phases_[k].second << " s";
        }
        Info<< " (" << steps_ << " steps)" << endl;
    }
};

}

#endif
