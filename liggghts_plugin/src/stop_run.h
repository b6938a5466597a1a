// Stopping a run from one rank with the reason in the log file as well as
// on the screen: LIGGGHTS's error->one writes the screen only, and liggfoam
// runs LIGGGHTS with -screen none, so the reason would be lost.
#ifndef LIGGFOAM_STOP_RUN_H
#define LIGGFOAM_STOP_RUN_H

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "error.h"
#include "lammps.h"

namespace liggfoam {

[[noreturn]] inline void stop_run_here(LAMMPS_NS::LAMMPS *lmp, const char *file, int line, const std::string &message) {
  int rank = 0;
  MPI_Comm_rank(lmp->world, &rank);
  if (lmp->logfile) {
    std::fprintf(lmp->logfile, "ERROR on proc %d: %s\n", rank, message.c_str());
    std::fflush(lmp->logfile);
  }
  lmp->error->one(file, line, message.c_str());
  std::abort();  // error->one does not return
}

}  // namespace liggfoam

#endif
