#include "stepLog.H"

#include "postProcessingTable.H"

#include <algorithm>
#include <cmath>

Foam::stepLog::stepLog(const Time& runTime, bool periodic)
:
    runTime_(runTime),
    every_(runTime.controlDict().get<label>("logEvery")),
    columns_{"pressure_drop", "inlet", "outlet", "imbalance", "mapping_source", "courant_max"},
    level_(messageStream::level)
{
    if (every_ < 0)
    {
        FatalIOErrorInFunction(runTime.controlDict())
            << "logEvery must be >= 0 (0: every writeInterval steps), got " << every_ << exit(FatalIOError);
    }
    if (every_ == 0)
    {
        // At each write of the gas fields: writeControl timeStep writes
        // every writeInterval steps; under another control, every step.
        const bool bySteps = runTime.controlDict().get<word>("writeControl") == "timeStep";
        every_ = bySteps ? max(label(1), runTime.controlDict().get<label>("writeInterval")) : 1;
    }
    if (periodic)
    {
        for (const char* name : {"superficial", "cells", "predicted", "target", "dpdy", "wall_force_gas"})
        {
            columns_.push_back(name);
        }
    }
    row_.assign(columns_.size(), NAN);

    if (Pstream::master())
    {
        bool fresh = false;
        table_ = openPostProcessingTable(runTime, "gasSteps.csv", fresh);
        table_->precision(17);  // each value read back as the double it was
        if (fresh)
        {
            *table_ << "time";
            for (const std::string& name : columns_) *table_ << ',' << name;
            *table_ << '\n';
        }
    }
}


Foam::stepLog::~stepLog()
{
    speak();
}


void Foam::stepLog::beginStep()
{
    whole_ = first_ || (runTime_.timeIndex() + 1) % every_ == 0;
    first_ = false;
    messageStream::level = whole_ ? level_ : 0;
}


void Foam::stepLog::set(const std::string& column, scalar value)
{
    const auto at = std::find(columns_.begin(), columns_.end(), column);
    if (at == columns_.end())
    {
        FatalErrorInFunction << "no column " << column.c_str() << " in gasSteps.csv" << exit(FatalError);
    }
    row_[at - columns_.begin()] = value;
}


void Foam::stepLog::endStep()
{
    if (table_)
    {
        *table_ << runTime_.value();
        for (const scalar value : row_)
        {
            *table_ << ',';
            if (std::isfinite(value)) *table_ << value;
        }
        *table_ << '\n';
        // Whole lines only: a reader (or a killed run's resume) never
        // meets half a row.
        table_->flush();
    }
    std::fill(row_.begin(), row_.end(), NAN);
    speak();
}


void Foam::stepLog::speak()
{
    messageStream::level = level_;
}
