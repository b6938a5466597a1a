// Stopping a run from one rank with the reason in the log file as well as
// on the screen: LIGGGHTS's error->one writes the screen only, and liggfoam
// runs LIGGGHTS with -screen none, so the reason would be lost.
#ifndef LIGGFOAM_STOP_RUN_H
#define LIGGFOAM_STOP_RUN_H

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "error.h"
#include "lammps.h"
#include "output.h"
#include "update.h"

namespace liggfoam {

[[noreturn]] inline void stop_run_here(LAMMPS_NS::LAMMPS *lmp, const char *file, int line, const std::string &message) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(lmp->world, &rank);
  MPI_Comm_size(lmp->world, &ranks);
  // The particles as the stop found them, for inspection (writing a
  // snapshot is collective: one rank only, as the others are not here).
  if (ranks == 1 && lmp->output->ndump > 0) {
    lmp->output->write_dump(lmp->update->ntimestep);
    if (lmp->logfile)
      std::fprintf(lmp->logfile, "the particles at the stop are in the snapshot of step " BIGINT_FORMAT "\n",
                   lmp->update->ntimestep);
  }
  if (lmp->logfile) {
    std::fprintf(lmp->logfile, "ERROR on proc %d: %s\n", rank, message.c_str());
    std::fflush(lmp->logfile);
  }
  lmp->error->one(file, line, message.c_str());
  std::abort();  // error->one does not return
}

// A clean stop asked for while a run goes (fix couple/socket's stop file):
// the run ends after the step, the next command that initialises throws
// RunStopped, and the driver writes the restart file between runs.
struct RequestedStop {
  std::string restart_file;  // empty: no stop asked for
  std::string message;       // for the log once the file is written
  bool writing = false;      // the driver's write_restart is under way
};

inline RequestedStop &requested_stop() {
  static RequestedStop stop;
  return stop;
}

struct RunStopped : std::exception {
  const char *what() const noexcept override { return "the run was stopped on request"; }
};

}  // namespace liggfoam

#endif
