// fix couple/socket: the DEM end of the coupling (coupling/PROTOCOL.md; the
// style page: docs/styles/fix_couple_socket.md).
// Every `interval` DEM steps the root rank gathers id, position, velocity,
// radius and mean drag of the group's particles, sends them to the CFD
// side, receives the gas at each particle and the cell porosity field, and
// hands the gas to fix pcdd/drag on every rank (matched by particle id).
//
// With `schedule overlapped` the root sends this exchange's particles and
// receives the gas of the previous one at once, so that the CFD step runs
// while the DEM advances (the gas lags one exchange; PROTOCOL.md).
//
// Syntax: fix ID group couple/socket ADDRESS drag PCDD_FIX_ID grid NX NY
//             [interval N] [timeout T] [capacity C] [schedule lockstep|overlapped]
//             [stop FILE RESTART]
//
// `stop FILE RESTART`: when FILE exists at an exchange, the run stops after
// the next step, the input ends there, the driver (main.cpp) writes the
// restart file RESTART ('*' the step) and the CFD side, told END, its time
// folder: a clean stop that can be continued like a periodic checkpoint.
#ifndef LIGGFOAM_FIX_COUPLE_SOCKET_H
#define LIGGFOAM_FIX_COUPLE_SOCKET_H

#include <memory>
#include <string>
#include <vector>

#include "fix.h"

#include "liggfoam/protocol.h"

namespace liggfoam {

class FixPcddDrag;

class FixCoupleSocket : public LAMMPS_NS::Fix {
 public:
  FixCoupleSocket(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  ~FixCoupleSocket() override;

  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void end_of_step() override;
  double compute_vector(int i) override;  // exchanges, s waiting for the CFD, s packing

  // Restart files: the exchange count and step (a continued run connects
  // again and goes on from the next exchange).
  void write_restart(FILE *fp) override;
  void restart(char *buf) override;

 private:
  std::string address_, drag_id_;
  int interval_ = 8;
  double timeout_ = 120.0;
  long capacity_ = 1000000;
  int grid_[2] = {0, 0};
  FixPcddDrag *drag_ = nullptr;
  std::unique_ptr<protocol::Channel> channel_;  // root rank only
  LAMMPS_NS::bigint last_exchange_step_ = -1;
  long exchanges_ = 0;
  bool connected_ = false;  // on every rank: the handshake is done
  double wait_seconds_ = 0.0, pack_seconds_ = 0.0;
  bool overlapped_ = false;
  bool answer_for_sent_ = false;  // overlapped, continued run: the first answer is for the ids sent with it
  std::vector<double> eps_field_;  // the latest cell porosity field
  std::string stop_file_, stop_restart_;
  LAMMPS_NS::bigint stop_step_ = -1;  // the step a requested stop ends at

  // Kept between exchanges, so that an exchange allocates nothing.
  static constexpr int kRow = 11;  // doubles per particle gathered from several ranks
  std::vector<double> local_rows_, all_rows_;
  std::vector<int64_t> gas_ids_;    // several ranks: the gas broadcast to all
  std::vector<double> gas_values_;
  std::vector<int64_t> local_ids_;
  std::vector<long> place_, rank_of_id_;
  std::vector<int> atom_at_;  // one rank: the local atom at each place of the frame
  uint8_t *out_frame_ = nullptr;  // the DEM_TO_CFD frame of this exchange, built in place
  size_t out_bytes_ = 0;
  protocol::FrameView in_;  // the CFD side's answer, read in place
  std::vector<int64_t> sent_ids_, previous_ids_;  // the ids sent with this and the previous exchange

  void handshake();
  static size_t frame_bytes(long n);  // DEM_TO_CFD for n particles
  void rank_by_id(const int64_t *ids, long n);  // place_: the id order
  void pack_particles(int64_t step, double time);  // root: the group's particles, in id order
  // The gas of n particles (by id) to fix pcdd/drag, for those this rank owns.
  void apply_gas(const int64_t *ids, long n, const double *u, const double *gradp, const double *eps_cell);
  void exchange();
  bool stop_requested();  // collective: does the stop file exist?
  void stop_after_this_step();
  void say_end();  // root: END to the CFD side and its END back
  [[noreturn]] void fail(const std::string &message);
};

}  // namespace liggfoam

#endif
