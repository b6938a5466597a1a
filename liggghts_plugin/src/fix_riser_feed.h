// fix riser/feed: the outlet and the feed of the riser (physics.md 2).
// Particles whose centre crosses the outlet plane are removed, each removal
// recorded (step, time, id, mass) and the outlet solid flux G_s written per
// time window; particles are fed at the lowest free places of the feed zone
// (random positions in the lowest band of one diameter with room, no
// overlap), one for each removed ("refill") or at a rate until a target
// count and then one for one ("rate"), so that the count holds after every
// step; a particle that finds no place stops the run. Deterministic for a
// given seed whatever the rank count: rank 0 draws every position against
// all particles in the zone.
// Syntax and keywords: docs/styles/fix_riser_feed.md.
#ifndef LIGGFOAM_FIX_RISER_FEED_H
#define LIGGFOAM_FIX_RISER_FEED_H

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "callback_timer.h"
#include "fix.h"

namespace liggfoam {

class FixRiserFeed : public LAMMPS_NS::Fix {
 public:
  FixRiserFeed(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  ~FixRiserFeed() override;

  int setmask() override;

  void post_run() override;
  void init() override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void end_of_step() override;
  double compute_vector(int i) override;

  // Restart files: the random generator and every counter and window.
  void write_restart(FILE *fp) override;
  void restart(char *buf) override;

 private:
  void parse_keywords(int narg, char **arg);
  liggfoam::CallbackTimer exchange_timer_, step_timer_;
  // Settings.
  double outlet_ = -1.0;                 // removal plane y [m]; < 0: box top
  double zone_lo_ = -1.0, zone_hi_ = -1.0;  // feed zone in y; < 0: from the box bottom to the outlet
  bool rate_mode_ = false;
  int rate_count_ = 0, rate_every_ = 1;
  LAMMPS_NS::bigint target_ = 0;
  unsigned long seed_ = 1;
  double diameter_ = -1.0, density_ = -1.0;  // of fed particles; < 0: from the group
  int type_ = 1;
  double feed_velocity_[2] = {0.0, 0.0};
  double window_ = 0.01;                 // G_s window [s]
  std::string flux_path_ = "outlet_flux.csv", removal_path_ = "outlet_removed.csv";
  bool overwrite_ = false;
  bool append_ = false;                // a continued run: add to the files, no header
  int tries_ = 1000;                   // random positions tried per band of one diameter
  // Steps a particle above the outlet may wait for LIGGGHTS's next
  // re-neighbouring before the fix asks for one (0: at the next step).
  int wait_ = 0;

  // State.
  std::mt19937_64 rng_;
  bool target_reached_ = false;
  LAMMPS_NS::bigint removed_ = 0, fed_ = 0;
  double feed_top_ = 0.0;                // highest centre a particle was fed at [m]
  LAMMPS_NS::bigint first_crossing_ = -1;  // step a particle first waited above the outlet; < 0: none
  double removed_mass_ = 0.0;
  bool windows_started_ = false;
  long window_index_ = 0;                // the window being filled
  double window_mass_ = 0.0;
  int window_count_ = 0;
  double last_flux_ = 0.0;
  std::FILE *flux_file_ = nullptr, *removal_file_ = nullptr;
  // The removal record's last column: the gas porosity at the particle
  // (fix pcdd/drag's), for the 3D-equivalent solids flux. A file continued
  // from a run made before that column keeps its own columns.
  bool removal_cell_eps_ = true;
  class FixPcddDrag *drag_ = nullptr;

  double now() const;
  int remove_crossed();                  // returns the global number removed
  void feed(LAMMPS_NS::bigint count);
  // Rank 0: draws the places of `count` particles against the occupied rows
  // `all` (y, x, radius), bands up to band_limit (beyond: set, no places).
  void place_fed(LAMMPS_NS::bigint count, const std::vector<double> &all, double band_limit,
                 std::vector<double> &placed, std::string &failure, int &beyond);
  void exchange_particles(bool rate_insertion);  // remove the crossed, feed (and insert at the rate)
  bool insertion_due() const;
  void close_windows_until(double time);
  std::FILE *open_output(const std::string &path, const char *header);
};

}  // namespace liggfoam

#endif
