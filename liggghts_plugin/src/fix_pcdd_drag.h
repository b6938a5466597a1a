// fix pcdd/drag: the gas-particle forces of physics.md 3.2 and 3.4 on every
// particle of the group: the local porosity eps_i from the SPH kernel sum
// over the particle's neighbourhood (PCDD), the drag of the chosen law, and
// the pressure-gradient force -V_p grad(p). The gas (velocity, pressure
// gradient, cell porosity) comes from a GasField: uniform or a cell file
// here, the socket in coupled runs. Syntax and keywords: docs/styles/fix_pcdd_drag.md.
#ifndef LIGGFOAM_FIX_PCDD_DRAG_H
#define LIGGFOAM_FIX_PCDD_DRAG_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "callback_timer.h"
#include "fix.h"

#include "drag_choice.h"
#include "gas_field.h"

namespace liggfoam {

class FixPcddDrag : public LAMMPS_NS::Fix {
 public:
  FixPcddDrag(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg);
  ~FixPcddDrag() override;

  int setmask() override;

  void post_run() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;

  double compute_scalar() override;     // lambda
  double compute_vector(int i) override; // total drag on the group, x y z [N]; virtual particles

  void grow_arrays(int nmax) override;
  void copy_arrays(int i, int j, int delflag) override;
  void set_arrays(int i) override;
  int pack_exchange(int i, double *buf) override;
  int unpack_exchange(int nlocal, double *buf) override;
  double memory_usage() override;

  // Restart files: lambda and the update schedule (global), every
  // per-particle column (eps_i, the gas, the drag sums).
  void write_restart(FILE *fp) override;
  void restart(char *buf) override;
  int pack_restart(int i, double *buf) override;
  void unpack_restart(int nlocal, int nth) override;
  int size_restart(int i) override;
  int maxsize_restart() override;

  // The coupling: the gas at local atom i as the CFD side computed it; the
  // fix then no longer samples its own field. Call mark_gas_updated() after
  // a batch, so that eps_i and the drag factors are renewed at the next step.
  void set_particle_gas(int i, const double velocity[3], const double pressure_gradient[3], double cell_eps);
  void mark_gas_updated();

  // Mean drag on local atom i over the steps since the last reset (the
  // impulse the gas gave it, per unit time; inline: the exchange asks for
  // every atom's), and the reset.
  void mean_drag(int i, double out[3]) const {
    const double *sum = per_atom_[i] + DRAG_SUM_X;
    const double scale = drag_sum_steps_ > 0 ? 1.0 / drag_sum_steps_ : 0.0;
    for (int k = 0; k < 3; ++k) out[k] = sum[k] * scale;
  }
  void reset_drag_sums();
  // The gas porosity at local atom i (its cell's eps_3D as the gas last gave it).
  double cell_porosity(int i) const { return per_atom_[i][CELL_EPS]; }

 private:
  // The gas the keywords name: uniform (velocity, pressure gradient, cell
  // porosity) or a cell field from a file.
  struct GasSpec {
    double velocity[3] = {0, 0, 0}, gradp[3] = {0, 0, 0}, cell_eps = 1.0;
    std::string file;
  };
  void parse_keywords(int narg, char **arg, GasSpec &gas);

  liggfoam::CallbackTimer neighbourhood_timer_, drag_timer_;
  // Per-atom columns of array_atom (dump custom: f_ID[1] .. f_ID[N_COLUMNS]); all
  // per-atom state lives here so that it moves and sorts with the atoms.
  enum Column { EPS = 0, DRAG_X, DRAG_Y, DRAG_Z, GAS_UX, GAS_UY, GAS_UZ,
                CELL_EPS, GRADP_X, GRADP_Y, GRADP_Z, FACTOR_A, FACTOR_B,
                DRAG_SUM_X, DRAG_SUM_Y, DRAG_SUM_Z,
                APPLIED_X, APPLIED_Y, APPLIED_Z,  // the force last added to f (drag - V grad p)
                RE_CACHE,                         // the law's Re^p cache (RE_CACHE_SIZE columns)
                FACTOR_H = RE_CACHE + RE_CACHE_SIZE,  // the correction's factor H at the law's porosity
                FORCE_CELL_EPS,  // the gas porosity at the particle that the current forces were prepared with
                N_COLUMNS };
  // Restart files written before the correction column hold two columns
  // fewer; they had no correction (H = 1).
  static constexpr int N_COLUMNS_BEFORE_CORRECTIONS = FACTOR_H;

  DragChoice drag_;  // law x porosity x correction (drag_choice.h); default: the study's
  GasProperties gas_{1.28, 1.7e-5};
  double smoothing_length_ = -1.0;  // h [m]; < 0: 2.5 d_p at init
  double eps_min_ = 0.45;
  double lambda_ = -1.0;            // < 0 until calibrated
  bool calibrate_ = true;
  // Virtual particles of the kernel sums: the mirror image across each side
  // wall (and the bottom, if asked) of every particle within 3h of it.
  enum class Mirror { none, walls, walls_bottom };
  Mirror mirror_ = Mirror::walls;
  double virtual_count_ = 0.0;      // global number of images at the last full update
  double domain_width_ = -1.0, domain_height_ = -1.0;  // < 0: box extent
  int every_ = 8;
  // The APPLIED columns hold the force added at the current step: after a
  // run of this input or read from a restart file. A later run's set-up then
  // adds that force again instead of recomputing it (the gas columns may
  // already hold the next exchange's gas), so that a run continued from a
  // restart file and one continued in the same process take the same steps.
  bool continuing_ = false;
  double max_overlap_ = HUGE_VAL;  // contact overlap / mean diameter that stops the run (off by default)
  // Whether an atom may have come without eps_i since the last update
  // (set_arrays, or one arriving from a rank that inserted it): only then
  // is the group searched for one at a step between updates.
  bool maybe_inserted_ = true;
  LAMMPS_NS::bigint last_update_ = -1;  // step of the last whole-neighbourhood update; < 0: at the next force evaluation

  std::unique_ptr<GasField> field_;
  bool gas_from_coupling_ = false;
  int drag_sum_steps_ = 0;
  double **per_atom_ = nullptr;
  // The drag's step columns (fix_pcdd_drag_forces.cpp): over the group's
  // atoms, what the forces of a step need besides the velocities, gathered
  // from the rows at the first step after an update and kept until the
  // next one or until atoms move between slots; with the Re^p cache and
  // the drag sums, which the steps renew here and in the rows.
  struct StepColumns {
    enum Value { GAS_X, GAS_Y, GAS_Z, VOLUME_GRADP_X, VOLUME_GRADP_Y, VOLUME_GRADP_Z, A, B, H, D_P, CACHE,
                 DRAG_SUM_X = CACHE + RE_CACHE_SIZE, DRAG_SUM_Y, DRAG_SUM_Z, N_VALUES };
    bool current = false;  // false: gather afresh at the next step
    int n = 0;
    std::vector<int> atoms;
    std::vector<double> values;  // N_VALUES columns of n
    double *column(int value) { return values.data() + static_cast<std::size_t>(value) * n; }
  };
  StepColumns step_;
  std::vector<double> block_scratch_;  // the law's slip, force and work for a block of the columns
  void load_step_columns();
  void forget_step_columns() { step_.current = false; }
  void add_drag_forces();
  double total_drag_[3] = {0, 0, 0};
  bool total_current_ = false;

  // The neighbourhood (fix_pcdd_drag_neighbourhood.cpp): at every update
  // the particles and their images are binned afresh in bins half the
  // kernel's reach wide, and each is paired with the slots of three
  // contiguous runs of bins (the rest of its row's next two bins, and five
  // bins of each of the two rows above): no pair list to build or keep, and
  // loops over contiguous memory.
  // Mirrored across a wall (left, right, bottom), or one period up or down
  // (a y-periodic box: the particles beyond the seam); 0: the particle.
  enum Image { IMAGE_LEFT = 1, IMAGE_RIGHT = 2, IMAGE_BOTTOM = 4, IMAGE_UP = 8, IMAGE_DOWN = 16 };
  static constexpr int MIRRORED = IMAGE_LEFT | IMAGE_RIGHT | IMAGE_BOTTOM;
  // A y-periodic box (one rank): the sums pair each particle with the
  // images one period away of those within the reach of the seam, and
  // LIGGGHTS's periodic ghosts (the same particles) are left out.
  bool periodic_y_ = false;
  int member_source_count() const;  // local + ghost atoms, or local only when periodic
  struct SweepBins {
    double lo[2] = {0, 0}, bin_size = 1.0;
    int nbx = 1, nby = 1;
    std::vector<int> start;  // each bin's first slot, and the end
    // The members (atoms and images) as found, then per slot (in bin
    // order): the atom (-1: an image), place, solid area in fixed-point
    // units, the overlap guard's reach (-inf for a mirror image), the
    // fixed-point sum.
    std::vector<int> member_atom, member_bin;
    std::vector<unsigned char> member_guarded;  // 0: a mirror image
    std::vector<double> member_x, member_y;
    std::vector<int> atom;
    std::vector<double> px, py, fixed_area, guard_reach;
    std::vector<std::int64_t> sum;
  };
  SweepBins bins_;
  // Every member in its bin, at the current places; the number of the
  // local atoms' mirror images (their virtual particles).
  double bin_members(Mirror mirror);

  static double slab_solid_area(double radius);  // pi d^2 / 6, a particle's solid area per slab thickness
  // Lambda-free solid fraction per local atom; `virtual_count`, if given,
  // gets the global number of mirror images of the local atoms.
  std::vector<double> kernel_sums(Mirror mirror, double *virtual_count = nullptr);
  // Calls add(x, y, image) for every mirror image of a particle at (x, y)
  // within `reach` of a mirroring wall and, in a y-periodic box, for its
  // image one period away when within `reach` of the seam (and that
  // image's mirror images); returns the number of mirror images of the
  // particle itself (its virtual particles).
  template <class Add> int for_each_image(Mirror mirror, double x, double y, double reach, Add add) const;
  std::vector<double> kernel_sums_of_new();  // the same for atoms inserted since the last update
  // Stops the run naming the pair of real particles that overlap most, if
  // that overlap exceeds max_overlap (called when the sums' check tripped).
  void stop_at_worst_overlap();
  void calibrate(const std::vector<double> &sums);
  void update_neighbourhood(bool only_new);  // eps_i and gas at the local atoms
  double largest_radius() const;
};

}  // namespace liggfoam

#endif
