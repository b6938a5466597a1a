// Wall time a fix spends in its callbacks over a run, so that a coupled run
// can say where its time goes (the stock "Other" line of LIGGGHTS lumps all
// fixes together). Each fix times its own phases and prints them at the end
// of the run: "fix NAME timing: PHASE S s (N calls), ..." with S the largest
// over the ranks. Only the time loop counts (not the set-up before it), so
// that the phases are parts of LIGGGHTS's "Loop time".
#ifndef LIGGFOAM_CALLBACK_TIMER_H
#define LIGGFOAM_CALLBACK_TIMER_H

#include <mpi.h>

#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>

#include "lammps.h"

namespace liggfoam {

class CallbackTimer {
 public:
  // Adds the time from construction to destruction to the timer.
  // `update->setupflag` is set while LIGGGHTS sets a run up.
  class Scope {
   public:
    Scope(CallbackTimer &timer, int setupflag) : timer_(timer), start_(MPI_Wtime()), counted_(setupflag == 0) {}
    ~Scope() {
      if (!counted_) return;
      timer_.seconds_ += MPI_Wtime() - start_;
      ++timer_.calls_;
    }
    Scope(const Scope &) = delete;
    Scope &operator=(const Scope &) = delete;

   private:
    CallbackTimer &timer_;
    double start_;
    bool counted_;
  };

  double seconds() const { return seconds_; }
  long calls() const { return calls_; }
  void reset() { seconds_ = 0.0, calls_ = 0; }

 private:
  double seconds_ = 0.0;
  long calls_ = 0;
};

// Print one line for a fix's phases to screen and log (collective), then
// reset the timers for the next run.
inline void report_timers(LAMMPS_NS::LAMMPS *lmp, const std::string &fix,
                          std::initializer_list<std::pair<const char *, CallbackTimer *>> phases) {
  std::string line = "fix " + fix + " timing:";
  bool first = true;
  for (const auto &[name, timer] : phases) {
    double local = timer->seconds(), largest = 0.0;
    MPI_Allreduce(&local, &largest, 1, MPI_DOUBLE, MPI_MAX, lmp->world);
    char part[160];
    std::snprintf(part, sizeof part, "%s %s %.6g s (%ld calls)", first ? "" : ",", name, largest, timer->calls());
    line += part;
    first = false;
    timer->reset();
  }
  int rank = 0;
  MPI_Comm_rank(lmp->world, &rank);
  if (rank == 0) {
    if (lmp->screen) std::fprintf(lmp->screen, "%s\n", line.c_str());
    if (lmp->logfile) std::fprintf(lmp->logfile, "%s\n", line.c_str());
  }
}

}  // namespace liggfoam

#endif
