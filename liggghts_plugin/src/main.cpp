// liggghts-pcdd: the stock LIGGGHTS driver over Debian's libliggghts, with
// the toolkit's styles registered before the input script is read.
// Command-line flags and input language are those of /usr/bin/liggghts.
#include <mpi.h>
#include <signal.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "input.h"
#include "lammps.h"
#include "signal_handling.h"

#include "private_access.h"
#include "stop_run.h"
#include "style_registry.h"

using LAMMPS_NS::LAMMPS;

namespace {

bool is_help_flag(const char *arg) {
  return std::strcmp(arg, "-h") == 0 || std::strcmp(arg, "-help") == 0;
}

// Same signal handling as stock LIGGGHTS: SIGINT/SIGTERM ask for a clean
// stop at the next step, SIGUSR1 for a restart file.
void install_signal_handlers() {
  struct sigaction quit_action, restart_action;
  std::memset(&quit_action, 0, sizeof quit_action);
  std::memset(&restart_action, 0, sizeof restart_action);
  quit_action.sa_handler = LAMMPS_NS::SignalHandler::int_handler;
  sigaction(SIGINT, &quit_action, nullptr);
  sigaction(SIGTERM, &quit_action, nullptr);
  restart_action.sa_handler = LAMMPS_NS::SignalHandler::usr1_handler;
  sigaction(SIGUSR1, &restart_action, nullptr);
}

}  // namespace

int main(int argc, char **argv) {
  install_signal_handlers();
  MPI_Init(&argc, &argv);

  // The stock constructor prints "-h" help and exits before styles could be
  // added, so take the flag out, build the instance, and print both lists.
  std::vector<char *> args;
  bool help = false;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && is_help_flag(argv[i])) help = true;
    else args.push_back(argv[i]);
  }
  char log_flag[] = "-log", log_none[] = "none";
  if (help) {  // no log.lammps for a help request
    args.push_back(log_flag);
    args.push_back(log_none);
  }
  args.push_back(nullptr);

  LAMMPS *lammps = new LAMMPS(static_cast<int>(args.size()) - 1, args.data(), MPI_COMM_WORLD);
  liggfoam::register_styles(*lammps);

  if (help) {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0 && lammps->screen) {
      liggfoam::private_access::print_stock_help(*lammps);
      liggfoam::print_toolkit_styles(lammps->screen);
    }
  } else {
    try {
      lammps->input->file();
    } catch (const liggfoam::RunStopped &) {
      // the rest of the input is not run
    }
    liggfoam::RequestedStop &stop = liggfoam::requested_stop();
    if (!stop.restart_file.empty()) {
      stop.writing = true;
      const std::string command = "write_restart " + stop.restart_file;
      lammps->input->one(command.c_str());
      int rank = 0;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      if (rank == 0 && lammps->logfile) std::fprintf(lammps->logfile, "%s\n", stop.message.c_str());
      if (rank == 0 && lammps->screen) std::fprintf(lammps->screen, "%s\n", stop.message.c_str());
    }
  }

  delete lammps;
  MPI_Finalize();
  return 0;
}
