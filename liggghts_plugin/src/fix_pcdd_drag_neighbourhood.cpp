// fix pcdd/drag's neighbourhood: the kernel sums sum_j W(r_ij, h) pi d_j^2 / 6
// over every particle and mirror image within the kernel's reach 3h.
//
// A sweep over bins, made afresh at every update: the particles (local and
// ghost) and their images are sorted into bins half the reach wide, and a
// slot is paired with the rest of its bin and the next two bins of its row
// (one run of slots) and with five bins of each of the two rows above (a
// run each), so that every pair within the reach is visited once, in loops
// over contiguous memory (vectorised). Pairs beyond the reach add zero: the
// kernel's shape is 0 there. Pairs of two images add only to images, whose
// sums are not read.
//
// The sums are accumulated in 64-bit fixed point (each term rounded to
// 2^-58 of a solid fraction), so that they are the same whatever the order
// of the terms: the binning, a restart or the rank count cannot change a
// result by a rounding.
#include "fix_pcdd_drag.h"
#include "cpu_path.h"
#include "stop_run.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <utility>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "neighbor.h"
#include "update.h"

#include "sph_kernel.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define LIGGFOAM_VECTOR_PAIRS 1
#endif

using namespace LAMMPS_NS;

namespace liggfoam {

namespace {

constexpr double FIXED_UNIT = 288230376151711744.0;  // 2^58 per unit solid fraction

inline std::int64_t fixed(double value) { return static_cast<std::int64_t>(value + 0.5); }

// Every pair's distance by this one expression (not hypot, which rounds
// differently): a pair gives the same term whichever path pairs it.
inline double distance(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

// The pairs of a slot (at xa, ya, with its fixed-point area and its guard
// reach) with the slots [from, to): its own sum's terms into sum_a, the
// partners' into their sums. The overlap guard: a pair of real particles
// closer than the sum of their guard reaches ((1 - max_overlap) times the
// radius, and a hair more) may overlap by more than max_overlap of their
// mean diameter; `overlapping` then turns true, and the run's deepest
// overlap is looked for exactly (an image's guard reach is -inf).
struct Slot {
  double x, y, fixed_area, guard_reach;
};

void pair_run(const Slot &a, int from, int to, const double *px, const double *py, const double *fa,
              const double *guard_reach, double inv_h, std::int64_t &sum_a, std::int64_t *sum, bool &overlapping) {
  for (int c = from; c < to; ++c) {
    const double r = distance(a.x - px[c], a.y - py[c]);
    const double w = morris_quintic_2d_shape(r * inv_h);
    sum_a += fixed(w * fa[c]);
    sum[c] += fixed(w * a.fixed_area);
    overlapping |= r < a.guard_reach + guard_reach[c];
  }
}

#ifdef LIGGFOAM_VECTOR_PAIRS
// GCC 12's AVX-512 headers trip -W(maybe-)uninitialized inside their own
// intrinsics (the masked forms' undefined sources); nothing here is.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#define LIGGFOAM_AVX512 __attribute__((target("avx512f,avx512dq")))

LIGGFOAM_AVX512 inline __m512d positive_fifth_power(__m512d v, __m512d zero) {
  v = _mm512_max_pd(v, zero);
  const __m512d v2 = _mm512_mul_pd(v, v);
  return _mm512_mul_pd(_mm512_mul_pd(v2, v2), v);
}

// pair_run eight slots at a time where the processor has AVX-512 (chosen
// at run time; the build's baseline is SSE2), the last few masked: the
// same operations in the same order (IEEE mul, add, sqrt, max; no fused
// multiply-add), the fixed-point terms truncated in the vector as the
// scalar cast truncates, so the same bits.
// A slot's runs in one call, so that its sums are reduced once.
LIGGFOAM_AVX512 void pair_runs_avx512(const Slot &a, const std::pair<int, int> *runs, int n_runs, const double *px,
                                      const double *py, const double *fa, const double *guard_reach, double inv_h,
                                      std::int64_t &sum_a, std::int64_t *sum, bool &overlapping) {
  const __m512d xa = _mm512_set1_pd(a.x), ya = _mm512_set1_pd(a.y), vinv_h = _mm512_set1_pd(inv_h);
  const __m512d zero = _mm512_setzero_pd(), three = _mm512_set1_pd(3.0), two = _mm512_set1_pd(2.0),
                one = _mm512_set1_pd(1.0), six = _mm512_set1_pd(6.0), fifteen = _mm512_set1_pd(15.0),
                half = _mm512_set1_pd(0.5);
  const __m512d fa_a = _mm512_set1_pd(a.fixed_area), guard_a = _mm512_set1_pd(a.guard_reach);
  __m512i own = _mm512_setzero_si512();
  __mmask8 close = 0;
  for (int k = 0; k < n_runs; ++k)
  for (int c = runs[k].first, to = runs[k].second; c < to; c += 8) {
    const __mmask8 lanes = to - c >= 8 ? static_cast<__mmask8>(0xff) : static_cast<__mmask8>((1u << (to - c)) - 1u);
    const __m512d dx = _mm512_sub_pd(xa, _mm512_maskz_loadu_pd(lanes, px + c));
    const __m512d dy = _mm512_sub_pd(ya, _mm512_maskz_loadu_pd(lanes, py + c));
    const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)));
    const __m512d q = _mm512_mul_pd(r, vinv_h);
    const __m512d w = _mm512_add_pd(_mm512_sub_pd(positive_fifth_power(_mm512_sub_pd(three, q), zero),
                                                  _mm512_mul_pd(six, positive_fifth_power(_mm512_sub_pd(two, q), zero))),
                                    _mm512_mul_pd(fifteen, positive_fifth_power(_mm512_sub_pd(one, q), zero)));
    const __m512d fa_c = _mm512_maskz_loadu_pd(lanes, fa + c);
    own = _mm512_add_epi64(own, _mm512_maskz_cvttpd_epi64(lanes, _mm512_add_pd(_mm512_mul_pd(w, fa_c), half)));
    const __m512i theirs = _mm512_maskz_cvttpd_epi64(lanes, _mm512_add_pd(_mm512_mul_pd(w, fa_a), half));
    _mm512_mask_storeu_epi64(sum + c, lanes, _mm512_add_epi64(_mm512_maskz_loadu_epi64(lanes, sum + c), theirs));
    close |= _mm512_mask_cmp_pd_mask(
        lanes, r, _mm512_add_pd(guard_a, _mm512_maskz_loadu_pd(lanes, guard_reach + c)), _CMP_LT_OQ);
  }
  sum_a += _mm512_reduce_add_epi64(own);
  overlapping |= close != 0;
}
#pragma GCC diagnostic pop

#define LIGGFOAM_AVX2 __attribute__((target("avx2")))

LIGGFOAM_AVX2 inline __m256d positive_fifth_power(__m256d v, __m256d zero) {
  v = _mm256_max_pd(v, zero);
  const __m256d v2 = _mm256_mul_pd(v, v);
  return _mm256_mul_pd(_mm256_mul_pd(v2, v2), v);
}

// The same four slots at a time where the processor has AVX2 but not
// AVX-512 (no vector conversion to 64-bit integers there: the fixed-point
// terms are truncated one by one, as the scalar cast does); each run's
// last few pairs go through pair_run.
LIGGFOAM_AVX2 void pair_runs_avx2(const Slot &a, const std::pair<int, int> *runs, int n_runs, const double *px,
                                  const double *py, const double *fa, const double *guard_reach, double inv_h,
                                  std::int64_t &sum_a, std::int64_t *sum, bool &overlapping) {
  const __m256d xa = _mm256_set1_pd(a.x), ya = _mm256_set1_pd(a.y), vinv_h = _mm256_set1_pd(inv_h);
  const __m256d zero = _mm256_setzero_pd(), three = _mm256_set1_pd(3.0), two = _mm256_set1_pd(2.0),
                one = _mm256_set1_pd(1.0), six = _mm256_set1_pd(6.0), fifteen = _mm256_set1_pd(15.0);
  const __m256d guard_a = _mm256_set1_pd(a.guard_reach);
  int close = 0;
  for (int k = 0; k < n_runs; ++k) {
    int c = runs[k].first;
    const int to = runs[k].second;
    for (; c + 4 <= to; c += 4) {
      const __m256d dx = _mm256_sub_pd(xa, _mm256_loadu_pd(px + c));
      const __m256d dy = _mm256_sub_pd(ya, _mm256_loadu_pd(py + c));
      const __m256d r = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
      const __m256d q = _mm256_mul_pd(r, vinv_h);
      const __m256d w = _mm256_add_pd(_mm256_sub_pd(positive_fifth_power(_mm256_sub_pd(three, q), zero),
                                                    _mm256_mul_pd(six, positive_fifth_power(_mm256_sub_pd(two, q), zero))),
                                      _mm256_mul_pd(fifteen, positive_fifth_power(_mm256_sub_pd(one, q), zero)));
      alignas(32) double wk[4];
      _mm256_store_pd(wk, w);
      for (int l = 0; l < 4; ++l) {
        sum_a += fixed(wk[l] * fa[c + l]);
        sum[c + l] += fixed(wk[l] * a.fixed_area);
      }
      close |= _mm256_movemask_pd(
          _mm256_cmp_pd(r, _mm256_add_pd(guard_a, _mm256_loadu_pd(guard_reach + c)), _CMP_LT_OQ));
    }
    pair_run(a, c, to, px, py, fa, guard_reach, inv_h, sum_a, sum, overlapping);
  }
  overlapping |= close != 0;
}

// The path of the pair runs (LIGGFOAM_SUMS_PATH: scalar or avx2 takes a
// narrower one; a test compares the paths' bits).
const CpuPath PAIR_PATH = cpu_path("LIGGFOAM_SUMS_PATH");
#endif

}  // namespace

double FixPcddDrag::slab_solid_area(double radius) { return M_PI * 4.0 * radius * radius / 6.0; }

template <class Add>
int FixPcddDrag::for_each_image(Mirror mirror, double x, double y, double reach, Add add) const {
  const double xlo = domain->boxlo[0], xhi = domain->boxhi[0], ylo = domain->boxlo[1], yhi = domain->boxhi[1];
  const bool mirrored = mirror != Mirror::none;
  const bool left = mirrored && x - xlo < reach, right = mirrored && xhi - x < reach;
  const bool bottom = mirror == Mirror::walls_bottom && y - ylo < reach;
  int n = 0;
  if (left) add(2.0 * xlo - x, y, IMAGE_LEFT), ++n;
  if (right) add(2.0 * xhi - x, y, IMAGE_RIGHT), ++n;
  if (bottom) {
    add(x, 2.0 * ylo - y, IMAGE_BOTTOM), ++n;
    // The corner: the image of the image, so that a corner is a wall on both sides.
    if (left) add(2.0 * xlo - x, 2.0 * ylo - y, IMAGE_LEFT | IMAGE_BOTTOM), ++n;
    if (right) add(2.0 * xhi - x, 2.0 * ylo - y, IMAGE_RIGHT | IMAGE_BOTTOM), ++n;
  }
  if (periodic_y_) {
    // The particle seen from beyond the seam: one period up when near the
    // bottom, down when near the top, with the mirror images of that image.
    const double period = yhi - ylo;
    for (const auto &[near, shift, kind] : {std::tuple{y - ylo < reach, period, IMAGE_UP},
                                            std::tuple{yhi - y < reach, -period, IMAGE_DOWN}}) {
      if (!near) continue;
      add(x, y + shift, kind);
      if (left) add(2.0 * xlo - x, y + shift, IMAGE_LEFT | kind);
      if (right) add(2.0 * xhi - x, y + shift, IMAGE_RIGHT | kind);
    }
  }
  return n;
}

int FixPcddDrag::member_source_count() const {
  return periodic_y_ ? atom->nlocal : atom->nlocal + atom->nghost;
}

double FixPcddDrag::bin_members(Mirror mirror) {
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nall = member_source_count();
  const double reach = 3.0 * smoothing_length_;
  SweepBins &g = bins_;

  // Members in input order: atoms, then (after each) its images within the reach.
  g.member_atom.clear();
  g.member_x.clear();
  g.member_y.clear();
  g.member_guarded.clear();
  double local_images = 0.0;
  for (int i = 0; i < nall; ++i) {
    if (!(mask[i] & groupbit)) continue;
    g.member_atom.push_back(i);
    g.member_x.push_back(x[i][0]);
    g.member_y.push_back(x[i][1]);
    g.member_guarded.push_back(1);
    const int images = for_each_image(mirror, x[i][0], x[i][1], reach, [&](double ix, double iy, int kind) {
      g.member_atom.push_back(-1 - i);  // an image of atom i
      g.member_x.push_back(ix);
      g.member_y.push_back(iy);
      // an image across the seam is a real particle: its overlaps count
      g.member_guarded.push_back(kind & MIRRORED ? 0 : 1);
    });
    if (i < atom->nlocal) local_images += images;
  }
  const int members = static_cast<int>(g.member_atom.size());
  double hi[2] = {-1e300, -1e300};
  g.lo[0] = g.lo[1] = 1e300;
  for (int m = 0; m < members; ++m) {
    g.lo[0] = std::min(g.lo[0], g.member_x[m]);
    hi[0] = std::max(hi[0], g.member_x[m]);
    g.lo[1] = std::min(g.lo[1], g.member_y[m]);
    hi[1] = std::max(hi[1], g.member_y[m]);
  }
  // Half the reach, and a hair more, so that two members within the reach
  // are at most two bins apart whatever the rounding of their bin's index.
  g.bin_size = 0.5 * reach * (1.0 + 1e-9);
  auto count = [&](int d) { return members ? static_cast<int>((hi[d] - g.lo[d]) / g.bin_size) + 1 : 1; };
  g.nbx = count(0);
  g.nby = count(1);
  const int nbins = g.nbx * g.nby;

  // Counting sort into bins; slots are members in bin order.
  g.member_bin.resize(members);
  g.start.assign(nbins + 1, 0);
  for (int m = 0; m < members; ++m) {
    const int bx = std::min(static_cast<int>((g.member_x[m] - g.lo[0]) / g.bin_size), g.nbx - 1);
    const int by = std::min(static_cast<int>((g.member_y[m] - g.lo[1]) / g.bin_size), g.nby - 1);
    g.member_bin[m] = bx + g.nbx * by;
    ++g.start[g.member_bin[m] + 1];
  }
  for (int b = 0; b < nbins; ++b) g.start[b + 1] += g.start[b];
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  const double fixed_per_area = morris_quintic_2d_norm(smoothing_length_) * FIXED_UNIT;
  g.atom.resize(members);
  for (auto *v : {&g.px, &g.py, &g.fixed_area, &g.guard_reach}) v->resize(members);
  // (1 - max_overlap) r, a hair more so that no pair beyond the limit is
  // missed by a rounding; -inf without the guard (max_overlap off or >= 1).
  const double guard_factor = max_overlap_ < 1.0 ? (1.0 - max_overlap_) * (1.0 + 1e-9) : -HUGE_VAL;
  for (int m = 0; m < members; ++m) {
    const int s = fill[g.member_bin[m]]++;
    const int i = g.member_atom[m] >= 0 ? g.member_atom[m] : -1 - g.member_atom[m];
    g.atom[s] = g.member_atom[m] >= 0 ? i : -1;
    g.px[s] = g.member_x[m];
    g.py[s] = g.member_y[m];
    g.fixed_area[s] = slab_solid_area(radius[i]) * fixed_per_area;
    g.guard_reach[s] = g.member_guarded[m] ? guard_factor * radius[i] : -HUGE_VAL;
  }
  return local_images;
}

std::vector<double> FixPcddDrag::kernel_sums(Mirror mirror, double *virtual_count) {
  const int nlocal = atom->nlocal;
  const double h = smoothing_length_;
  const double images = bin_members(mirror);
  SweepBins &g = bins_;
  if (virtual_count) MPI_Allreduce(&images, virtual_count, 1, MPI_DOUBLE, MPI_SUM, world);

  const int members = static_cast<int>(g.atom.size());
  g.sum.assign(members, 0);
  const double inv_h = 1.0 / h;
  const double *px = g.px.data(), *py = g.py.data(), *fa = g.fixed_area.data(), *guard = g.guard_reach.data();
  std::int64_t *sum = g.sum.data();
  bool overlapping = false;
  // The slots of bins bx - 2 .. bx + 2 of row by (clipped): one run.
  auto row_run = [&](int bx, int by) {
    if (by >= g.nby) return std::pair<int, int>(0, 0);
    const int row = g.nbx * by;
    return std::pair<int, int>(g.start[row + std::max(bx - 2, 0)], g.start[row + std::min(bx + 2, g.nbx - 1) + 1]);
  };
  for (int by = 0; by < g.nby; ++by)
    for (int bx = 0; bx < g.nbx; ++bx) {
      const int b = bx + g.nbx * by;
      const int row_end = row_run(bx, by).second;
      const std::pair<int, int> above[2] = {row_run(bx, by + 1), row_run(bx, by + 2)};
      for (int s = g.start[b]; s < g.start[b + 1]; ++s) {
        const Slot a{px[s], py[s], fa[s], guard[s]};
        std::int64_t sum_a = 0;
        const std::pair<int, int> runs[3] = {{s + 1, row_end}, above[0], above[1]};
#ifdef LIGGFOAM_VECTOR_PAIRS
        if (PAIR_PATH == CpuPath::avx512)
          pair_runs_avx512(a, runs, 3, px, py, fa, guard, inv_h, sum_a, sum, overlapping);
        else if (PAIR_PATH == CpuPath::avx2)
          pair_runs_avx2(a, runs, 3, px, py, fa, guard, inv_h, sum_a, sum, overlapping);
        else
#endif
          for (const auto &run : runs)
            pair_run(a, run.first, run.second, px, py, fa, guard, inv_h, sum_a, sum, overlapping);
        sum[s] += sum_a;
      }
    }

  const double self = morris_quintic_2d_shape(0.0);
  std::vector<double> sums(nlocal, 0.0);
  for (int s = 0; s < members; ++s) {
    const int i = g.atom[s];
    if (i >= 0 && i < nlocal) sums[i] = static_cast<double>(sum[s] + fixed(self * fa[s])) / FIXED_UNIT;
  }
  if (overlapping) stop_at_worst_overlap();
  return sums;
}

std::vector<double> FixPcddDrag::kernel_sums_of_new() {
  // The sums of the particles inserted since the last full update only
  // (a few per insertion), each against every particle: far cheaper than
  // all pairs, and the same terms.
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, nall = member_source_count();
  const double h = smoothing_length_, inv_h = 1.0 / h, reach = 3.0 * h;
  const double fixed_per_area = morris_quintic_2d_norm(h) * FIXED_UNIT;
  std::vector<double> sums(nlocal, 0.0);
  for (int i = 0; i < nlocal; ++i) {
    if (!(mask[i] & groupbit) || per_atom_[i][EPS] >= 0.0) continue;
    std::int64_t sum = fixed(morris_quintic_2d_shape(0.0) * slab_solid_area(radius[i]) * fixed_per_area);
    for (int j = 0; j < nall; ++j) {
      if (!(mask[j] & groupbit)) continue;
      const double area = slab_solid_area(radius[j]) * fixed_per_area;
      auto add = [&](double sx, double sy, int) {
        const double r = distance(x[i][0] - sx, x[i][1] - sy);
        if (r < reach) sum += fixed(morris_quintic_2d_shape(r * inv_h) * area);
      };
      if (j != i) add(x[j][0], x[j][1], 0);
      for_each_image(mirror_, x[j][0], x[j][1], reach, add);
    }
    sums[i] = static_cast<double>(sum) / FIXED_UNIT;
  }
  return sums;
}

void FixPcddDrag::stop_at_worst_overlap() {
  // Every pair of real particles, binned afresh, searched one by one for
  // the deepest overlap (overlap / mean diameter = (r_a + r_b - r) / (r_a + r_b)).
  double **x = atom->x;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal, nall = atom->nlocal + atom->nghost;
  double worst = 0.0;
  int worst_a = -1, worst_b = -1;
  for (int a = 0; a < nall; ++a) {
    if (!(atom->mask[a] & groupbit)) continue;
    for (int b = a + 1; b < nall; ++b) {
      if (!(atom->mask[b] & groupbit) || (a >= nlocal && b >= nlocal)) continue;
      const double r = std::hypot(x[a][0] - x[b][0], x[a][1] - x[b][1]);
      const double contact = radius[a] + radius[b];
      if (r < contact && (contact - r) / contact > worst) {
        worst = (contact - r) / contact;
        worst_a = a;
        worst_b = b;
      }
    }
  }
  if (worst_a < 0 || worst <= max_overlap_) return;
  char msg[320];
  std::snprintf(msg, sizeof msg,
                "fix pcdd/drag, step " BIGINT_FORMAT ": particles %d and %d at (%.6g, %.6g) m overlap by %.3g %% of "
                "their mean diameter, above max_overlap %.3g %% (contacts too soft or the DEM step too long)",
                update->ntimestep, atom->tag[worst_a], atom->tag[worst_b], x[worst_a][0], x[worst_a][1],
                100.0 * worst, 100.0 * max_overlap_);
  stop_run_here(lmp, FLERR, msg);
}

}  // namespace liggfoam
