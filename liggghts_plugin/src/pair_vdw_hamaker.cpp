#include "pair_vdw_hamaker.h"
#include "cpu_path.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "fix.h"
#include "neigh_list.h"
#include "neighbor.h"

using namespace LAMMPS_NS;

namespace liggfoam {

PairVdwHamaker::PairVdwHamaker(LAMMPS *lmp) : Pair(lmp) {
  single_enable = 0;
  restartinfo = 1;
}

PairVdwHamaker::~PairVdwHamaker() {
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

void PairVdwHamaker::allocate() {
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  for (int i = 1; i <= n; ++i)
    for (int j = i; j <= n; ++j) setflag[i][j] = 0;
}

void PairVdwHamaker::settings(int narg, char **arg) {
  if (narg < 1)
    error->all(FLERR, "Illegal pair_style vdw/hamaker command: expected the Hamaker constant [J]");
  hamaker_ = force->numeric(FLERR, arg[0]);
  if (!(hamaker_ > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: Hamaker constant must be > 0");
  for (int iarg = 1; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg)
      error->all(FLERR, ("pair_style vdw/hamaker: keyword '" + key + "' needs a value").c_str());
    const double value = force->numeric(FLERR, arg[iarg + 1]);
    if (key == "h0") {
      if (!(value > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: h0 must be > 0");
      h0_ = value;
    } else if (key == "cutgap") {
      if (!(value > 0.0)) error->all(FLERR, "pair_style vdw/hamaker: cutgap must be > 0");
      cut_gap_ = value;
      cut_gap_given_ = true;
    } else {
      error->all(FLERR, ("pair_style vdw/hamaker: unknown keyword '" + key +
                         "' (known: h0, cutgap)").c_str());
    }
  }
  if (!(h0_ > 0.0))
    error->all(FLERR, "pair_style vdw/hamaker: give h0, the minimum separation that caps the force [m]");
}

void PairVdwHamaker::write_restart_settings(FILE *fp) {
  const double values[4] = {hamaker_, h0_, cut_gap_, cut_gap_given_ ? 1.0 : 0.0};
  std::fwrite(values, sizeof(double), 4, fp);
}

void PairVdwHamaker::read_restart_settings(FILE *fp, int, int) {
  // Without them a run continued from a restart file would have H_a = 0.
  double values[4] = {0.0, 0.0, 0.0, 0.0};
  if (comm->me == 0 && std::fread(values, sizeof(double), 4, fp) != 4)
    error->one(FLERR, "pair vdw/hamaker: restart file cut short");
  MPI_Bcast(values, 4, MPI_DOUBLE, 0, world);
  hamaker_ = values[0];
  h0_ = values[1];
  cut_gap_ = values[2];
  cut_gap_given_ = values[3] != 0.0;
}

void PairVdwHamaker::coeff(int narg, char **arg) {
  if (narg != 2)
    error->all(FLERR, "pair_coeff for vdw/hamaker takes the two type ranges only (the "
                      "constants are pair_style arguments)");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  force->bounds(arg[0], atom->ntypes, ilo, ihi);
  force->bounds(arg[1], atom->ntypes, jlo, jhi);
  int count = 0;
  for (int i = ilo; i <= ihi; ++i)
    for (int j = std::max(jlo, i); j <= jhi; ++j) {
      setflag[i][j] = 1;
      ++count;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients (vdw/hamaker)");
}

double PairVdwHamaker::largest_radius() const {
  // Particles present now, and those that insertion fixes will add later
  // (as pair gran sizes its own cut-off).
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) local = std::max(local, atom->radius[i]);
  for (int f = 0; f < modify->nfix; ++f) {
    if (!modify->fix[f]->use_rad_for_cut_neigh_and_ghost()) continue;
    for (int t = 1; t <= atom->ntypes; ++t) local = std::max(local, modify->fix[f]->max_rad(t));
  }
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, world);
  return global;
}

void PairVdwHamaker::init_style() {
  if (!atom->radius_flag)
    error->all(FLERR, "pair vdw/hamaker needs per-particle radius (atom_style granular or sphere)");
  max_radius_ = largest_radius();
  if (!(max_radius_ > 0.0))
    error->all(FLERR, "pair vdw/hamaker: no particles and no insertion fix, cannot size the cut-off");
  if (!cut_gap_given_) cut_gap_ = max_radius_;
  if (cut_gap_ <= h0_)
    error->all(FLERR, "pair vdw/hamaker: cutgap must be larger than h0");
  // No LIGGGHTS list: the style keeps its own (near_pair_list.h), renewed
  // whenever LIGGGHTS re-neighbours.
  pairs_built_at_ = -1;
}

double PairVdwHamaker::init_one(int i, int j) {
  // The neighbour list must hold every pair whose gap is below cutgap:
  // centre distance up to two of the largest radii plus that gap.
  return 2.0 * max_radius_ + cut_gap_;
}

namespace {

// H_a R_eff / (6 s^2) along the line of centres, over r for the unit
// vector (negative: attraction); zero beyond the cut-off gap.
inline double vdw_pair_scale(const double delta[3], double ri, double rj, double coefficient, double cut_gap,
                             double h0) {
  const double r = std::sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]);
  const double gap = r - ri - rj;
  const double s = std::max(gap, h0);
  const double inside = static_cast<double>((gap < cut_gap) & (r > 0.0));
  return -inside * coefficient * ri * rj / ((ri + rj) * s * s * (r > 0.0 ? r : 1.0));
}

// Listed pairs [from, count): the force on the first atom, and on the
// second (zero where the second is a ghost: an owned-ghost pair is listed
// on both owners, without newton, and a ghost's force is its owner's).
void vdw_pair_forces(std::size_t from, std::size_t count, std::size_t both_owned, const int *first,
                     const int *second, const double *x, const double *radius, double coefficient, double cut_gap,
                     double h0, double *const on_first[3], double *const on_second[3]) {
  for (std::size_t k = from; k < count; ++k) {
    const int i = first[k], j = second[k];
    const double delta[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
    const double fpair = vdw_pair_scale(delta, radius[i], radius[j], coefficient, cut_gap, h0);
    const double own = k < both_owned ? 1.0 : 0.0;
    for (int d = 0; d < 3; ++d) {
      on_first[d][k] = delta[d] * fpair;
      on_second[d][k] = own * delta[d] * fpair;
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define LIGGFOAM_AVX512_PAIRS 1
// GCC 12's AVX-512 headers trip -W(maybe-)uninitialized inside their own
// intrinsics (the masked forms' undefined sources); nothing here is.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// Eight doubles at base[index]: a masked gather from zero (the unmasked
// form's header leaves its source undefined, which GCC warns about).
__attribute__((target("avx512f"))) inline __m512d gather(__m256i index, const double *base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), static_cast<__mmask8>(0xff), index, base, 8);
}

// Eight pairs at a time where the processor has AVX-512 (chosen at run
// time; the build's baseline is SSE2): vdw_pair_scale's operations in its
// order (IEEE mul, add, div, sqrt, max; no fused multiply-add), so the
// same bits. The pairs within the cut-off of each eight go into `inside`
// (a bit each): the others' forces are zero, and adding a zero leaves a
// force as it was (LIGGGHTS's forces start at +0 and are sums, never -0).
// Returns the first pair left undone.
__attribute__((target("avx512f"))) std::size_t vdw_pair_forces_avx512(
    std::size_t count, std::size_t both_owned, const int *first, const int *second, const double *x,
    const double *radius, double coefficient, double cut_gap, double h0, double *const on_first[3],
    double *const on_second[3], unsigned char *inside_bits) {
  const __m512d vcoefficient = _mm512_set1_pd(coefficient), vcut = _mm512_set1_pd(cut_gap), vh0 = _mm512_set1_pd(h0);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), minus_one = _mm512_set1_pd(-1.0),
                minus_zero = _mm512_set1_pd(-0.0);
  const __m256i three = _mm256_set1_epi32(3), lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t k = 0;
  for (; k + 8 <= count; k += 8) {
    const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(first + k));
    const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(second + k));
    const __m256i i3 = _mm256_mullo_epi32(vi, three), j3 = _mm256_mullo_epi32(vj, three);
    __m512d delta[3];
    for (int d = 0; d < 3; ++d)
      delta[d] = _mm512_sub_pd(gather(i3, x + d), gather(j3, x + d));
    const __m512d ri = gather(vi, radius), rj = gather(vj, radius);
    const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(delta[0], delta[0]), _mm512_mul_pd(delta[1], delta[1])),
        _mm512_mul_pd(delta[2], delta[2])));
    const __m512d gap = _mm512_sub_pd(_mm512_sub_pd(r, ri), rj);
    // std::max(gap, h0): h0 unless h0 < gap
    const __m512d s = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(vh0, gap, _CMP_LT_OQ), vh0, gap);
    const __mmask8 positive = _mm512_cmp_pd_mask(r, zero, _CMP_GT_OQ);
    const __mmask8 inside = _mm512_cmp_pd_mask(gap, vcut, _CMP_LT_OQ) & positive;
    const __m512d minus_inside = _mm512_mask_blend_pd(inside, minus_zero, minus_one);
    const __m512d safe_r = _mm512_mask_blend_pd(positive, one, r);
    const __m512d numerator = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(minus_inside, vcoefficient), ri), rj);
    const __m512d denominator =
        _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_add_pd(ri, rj), s), s), safe_r);
    const __m512d fpair = _mm512_div_pd(numerator, denominator);
    const __m256i index = _mm256_add_epi32(lanes, _mm256_set1_epi32(static_cast<int>(k)));
    const __mmask8 owned = _mm512_cmp_epi64_mask(_mm512_cvtepi32_epi64(index),
                                                 _mm512_set1_epi64(static_cast<long long>(both_owned)), _MM_CMPINT_LT);
    const __m512d own = _mm512_mask_blend_pd(owned, zero, one);
    for (int d = 0; d < 3; ++d) {
      _mm512_storeu_pd(on_first[d] + k, _mm512_mul_pd(delta[d], fpair));
      _mm512_storeu_pd(on_second[d] + k, _mm512_mul_pd(_mm512_mul_pd(own, delta[d]), fpair));
    }
    inside_bits[k / 8] = inside;
  }
  return k;
}
#pragma GCC diagnostic pop

// Whether to take the AVX-512 path (LIGGFOAM_VDW_PATH = scalar takes the
// scalar one; a test compares the paths' bits).
const bool HAS_AVX512 = cpu_path("LIGGFOAM_VDW_PATH") == CpuPath::avx512;
#endif

}  // namespace

void PairVdwHamaker::compute(int eflag, int vflag) {
  if (eflag || vflag) ev_setup(eflag, vflag);
  else evflag = vflag_fdotr = eflag_global = eflag_atom = 0;

  const double *x = atom->x[0];  // LAMMPS's per-atom arrays are contiguous rows
  double *f = atom->f[0];
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  if (neighbor->ncalls != pairs_built_at_) {
    // Pairs that can come within cutgap before the next re-neighbouring:
    // LIGGGHTS re-neighbours before any atom has moved half the skin.
    pairs_.build(x, radius, nlocal, nlocal + atom->nghost, cut_gap_ + neighbor->skin);
    pairs_built_at_ = neighbor->ncalls;
  }

  // Two passes: each listed pair's force (eight at a time where the
  // processor has AVX-512; a pair beyond the cut-off gets zero: whether it
  // is inside is data a branch would mispredict), then the forces added to
  // the atoms in the list's order, so that every atom's sum takes its terms
  // in the same order: those of the pairs marked inside, eight marks a byte
  // (a pair of the scalar loop is always marked).
  const std::size_t both_owned = pairs_.both_owned(), count = pairs_.size();
  inside_bits_.assign(count / 8 + 1, 0xff);
  pair_forces_.resize(6 * std::max<std::size_t>(count, 1));
  double *on_first[3], *on_second[3];
  for (int d = 0; d < 3; ++d) {
    on_first[d] = pair_forces_.data() + d * count;
    on_second[d] = pair_forces_.data() + (3 + d) * count;
  }
  std::size_t done = 0;
#ifdef LIGGFOAM_AVX512_PAIRS
  if (HAS_AVX512)
    done = vdw_pair_forces_avx512(count, both_owned, pairs_.first(), pairs_.second(), x, radius, hamaker_ / 6.0,
                                  cut_gap_, h0_, on_first, on_second, inside_bits_.data());
#endif
  vdw_pair_forces(done, count, both_owned, pairs_.first(), pairs_.second(), x, radius, hamaker_ / 6.0, cut_gap_, h0_,
                  on_first, on_second);
  const int *first = pairs_.first(), *second = pairs_.second();
  for (std::size_t group = 0; 8 * group < count; ++group)
    for (unsigned bits = inside_bits_[group]; bits != 0; bits &= bits - 1) {
      const std::size_t k = 8 * group + static_cast<std::size_t>(__builtin_ctz(bits));
      if (k >= count) break;
      const int i = first[k], j = second[k];
      for (int d = 0; d < 3; ++d) {
        f[3 * i + d] += on_first[d][k];
        f[3 * j + d] -= on_second[d][k];
      }
    }
  // Virial only (LIGGGHTS has no thermo keyword for the pair energy).
  if (evflag)
    for (std::size_t k = 0; k < count; ++k) {
      const int i = first[k], j = second[k];
      double delta[3];
      for (int d = 0; d < 3; ++d) delta[d] = x[3 * i + d] - x[3 * j + d];
      const double fpair = vdw_pair_scale(delta, radius[i], radius[j], hamaker_ / 6.0, cut_gap_, h0_);
      if (fpair != 0.0) ev_tally(i, j, nlocal, 0, 0.0, 0.0, fpair, delta[0], delta[1], delta[2]);
    }

  if (vflag_fdotr) virial_fdotr_compute();
}

}  // namespace liggfoam
