// fix pcdd/drag's neighbourhood: the kernel sums sum_j W(r_ij, h) pi d_j^2 / 6
// over every particle and mirror image within the kernel's reach 3h.
//
// A Verlet list: the pairs within the reach plus a skin, found by binning
// local + ghost atoms and their images, are kept over many updates (the
// particles move a few um per exchange against a skin of tens of um) and
// rebuilt once a particle has moved more than half the skin, once too many
// particles are new to it, or (several ranks) once LIGGGHTS has moved atoms
// between ranks. Particles removed since the build drop out of it; those
// inserted since are paired through the build's bins.
//
// The sums are accumulated in 64-bit fixed point (each term rounded to
// 2^-58 of a solid fraction), so that they are the same whatever the order
// of the terms: the list's history, a restart or the rank count cannot
// change a result by a rounding.
#include "fix_pcdd_drag.h"
#include "stop_run.h"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "neighbor.h"
#include "update.h"

#include "sph_kernel.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define LIGGFOAM_AVX2_PAIRS 1
#endif

using namespace LAMMPS_NS;

namespace liggfoam {

namespace {

constexpr double FIXED_UNIT = 288230376151711744.0;  // 2^58 per unit solid fraction
constexpr double IMAGE_PENALTY = -1e300;             // keeps an image's pairs out of the overlap guard

inline std::int64_t fixed(double value) { return static_cast<std::int64_t>(value + 0.5); }

// Every pair's distance by this one expression (not hypot, which rounds
// differently): a pair gives the same term whichever path pairs it.
inline double distance(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

#ifdef LIGGFOAM_AVX2_PAIRS
// max(v, 0)^5, as the scalar kernel shape's positive_part and powers.
__attribute__((target("avx2"))) inline __m256d positive_fifth_power(__m256d v, __m256d zero) {
  v = _mm256_max_pd(v, zero);
  const __m256d v2 = _mm256_mul_pd(v, v);
  return _mm256_mul_pd(_mm256_mul_pd(v2, v2), v);
}

// Four pairs at a time where the processor has AVX2 (chosen at run time;
// the build's baseline is SSE2): the operations of the two-at-a-time and
// scalar loops in the same order (IEEE mul, add, sqrt, max; no fused
// multiply-add), so the same bits, and the fixed-point sums do not depend
// on the order of their terms. Returns the first pair left undone.
__attribute__((target("avx2"))) int kernel_pairs_avx2(int k, int end, const int *partner, const double *px,
                                                      const double *py, const double *prad, const double *fa,
                                                      const double *penalty, double xa, double ya, double ra,
                                                      double fa_a, double pen_a, double inv_h, double guard,
                                                      std::int64_t &sum_a, std::int64_t *sum, double &excess_a) {
  const __m256d vxa = _mm256_set1_pd(xa), vya = _mm256_set1_pd(ya), vinv_h = _mm256_set1_pd(inv_h);
  const __m256d zero = _mm256_setzero_pd(), three = _mm256_set1_pd(3.0), two = _mm256_set1_pd(2.0),
                one = _mm256_set1_pd(1.0), six = _mm256_set1_pd(6.0), fifteen = _mm256_set1_pd(15.0);
  const __m256d vra = _mm256_set1_pd(ra), vguard = _mm256_set1_pd(guard), vpen_a = _mm256_set1_pd(pen_a);
  __m256d vexcess = _mm256_set1_pd(excess_a);
  for (; k + 3 < end; k += 4) {
    // Four loads each rather than a gather instruction (microcoded and
    // slower on several processors).
    const int b0 = partner[k], b1 = partner[k + 1], b2 = partner[k + 2], b3 = partner[k + 3];
    const __m256d dx = _mm256_sub_pd(vxa, _mm256_set_pd(px[b3], px[b2], px[b1], px[b0]));
    const __m256d dy = _mm256_sub_pd(vya, _mm256_set_pd(py[b3], py[b2], py[b1], py[b0]));
    const __m256d r = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
    const __m256d q = _mm256_mul_pd(r, vinv_h);
    const __m256d w = _mm256_add_pd(_mm256_sub_pd(positive_fifth_power(_mm256_sub_pd(three, q), zero),
                                                  _mm256_mul_pd(six, positive_fifth_power(_mm256_sub_pd(two, q), zero))),
                                    _mm256_mul_pd(fifteen, positive_fifth_power(_mm256_sub_pd(one, q), zero)));
    alignas(32) double wk[4];
    _mm256_store_pd(wk, w);
    sum_a += fixed(wk[0] * fa[b0]) + fixed(wk[1] * fa[b1]) + fixed(wk[2] * fa[b2]) + fixed(wk[3] * fa[b3]);
    sum[b0] += fixed(wk[0] * fa_a);
    sum[b1] += fixed(wk[1] * fa_a);
    sum[b2] += fixed(wk[2] * fa_a);
    sum[b3] += fixed(wk[3] * fa_a);
    const __m256d contact = _mm256_add_pd(vra, _mm256_set_pd(prad[b3], prad[b2], prad[b1], prad[b0]));
    const __m256d e = _mm256_add_pd(
        _mm256_add_pd(_mm256_sub_pd(_mm256_sub_pd(contact, r), _mm256_mul_pd(vguard, contact)), vpen_a),
        _mm256_set_pd(penalty[b3], penalty[b2], penalty[b1], penalty[b0]));
    vexcess = _mm256_max_pd(vexcess, e);
  }
  alignas(32) double ek[4];
  _mm256_store_pd(ek, vexcess);
  excess_a = std::max(std::max(ek[0], ek[1]), std::max(ek[2], ek[3]));
  return k;
}

// Whether to take the AVX2 path: the processor has it and LIGGFOAM_SCALAR_SUMS
// is not set (then the SSE2 and scalar loops alone: a test compares the two
// paths' bits). Asked once, while the program's statics are made, which may
// be before libgcc has probed the processor: hence __builtin_cpu_init.
bool avx2_pairs_wanted() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && std::getenv("LIGGFOAM_SCALAR_SUMS") == nullptr;
}
const bool HAS_AVX2 = avx2_pairs_wanted();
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

void FixPcddDrag::image_position(int image, double x, double y, double &ix, double &iy) const {
  ix = image & IMAGE_LEFT ? 2.0 * domain->boxlo[0] - x : image & IMAGE_RIGHT ? 2.0 * domain->boxhi[0] - x : x;
  const double period = domain->boxhi[1] - domain->boxlo[1];
  iy = image & IMAGE_BOTTOM ? 2.0 * domain->boxlo[1] - y
       : image & IMAGE_UP   ? y + period
       : image & IMAGE_DOWN ? y - period
                            : y;
}

int FixPcddDrag::member_source_count() const {
  return periodic_y_ ? atom->nlocal : atom->nlocal + atom->nghost;
}

int FixPcddDrag::atom_of_tag(int tag) const {
  if (tag <= 0 || tag > atom->map_tag_max) return -1;
  const int i = atom->map(tag);
  if (i < 0 || i >= atom->nlocal + atom->nghost || atom->tag[i] != tag || !(atom->mask[i] & groupbit)) return -1;
  return i;
}

void FixPcddDrag::build_list(Mirror mirror) {
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nall = member_source_count();
  NeighbourList &l = list_;
  const double cut = 3.0 * smoothing_length_ + l.skin, cut2 = cut * cut;

  // Members in input order: atoms, then (after each) its images within the cut.
  std::vector<int> tag, image;
  std::vector<double> mx, my;
  for (int i = 0; i < nall; ++i) {
    if (!(mask[i] & groupbit)) continue;
    tag.push_back(atom->tag[i]);
    image.push_back(0);
    mx.push_back(x[i][0]);
    my.push_back(x[i][1]);
    for_each_image(mirror, x[i][0], x[i][1], cut, [&](double ix, double iy, int kind) {
      tag.push_back(atom->tag[i]);
      image.push_back(kind);
      mx.push_back(ix);
      my.push_back(iy);
    });
  }
  const int members = static_cast<int>(tag.size());
  l.lo[0] = l.lo[1] = 1e300;
  double hi[2] = {-1e300, -1e300};
  for (int m = 0; m < members; ++m) {
    l.lo[0] = std::min(l.lo[0], mx[m]);
    hi[0] = std::max(hi[0], mx[m]);
    l.lo[1] = std::min(l.lo[1], my[m]);
    hi[1] = std::max(hi[1], my[m]);
  }
  l.bin_size = cut;
  l.nbx = members ? std::max(1, static_cast<int>((hi[0] - l.lo[0]) / cut) + 1) : 1;
  l.nby = members ? std::max(1, static_cast<int>((hi[1] - l.lo[1]) / cut) + 1) : 1;
  const int nbins = l.nbx * l.nby;

  // Counting sort into bins; slots are members in bin order.
  std::vector<int> bin(members);
  l.start.assign(nbins + 1, 0);
  for (int m = 0; m < members; ++m) {
    bin[m] = l.bin_of(mx[m], my[m]);
    ++l.start[bin[m] + 1];
  }
  for (int b = 0; b < nbins; ++b) l.start[b + 1] += l.start[b];
  std::vector<int> fill(l.start.begin(), l.start.end() - 1);
  l.tag.resize(members);
  l.image.resize(members);
  l.x0.resize(members);
  l.y0.resize(members);
  for (int m = 0; m < members; ++m) {
    const int s = fill[bin[m]]++;
    l.tag[s] = tag[m];
    l.image[s] = image[m];
    l.x0[s] = mx[m];
    l.y0[s] = my[m];
  }

  // The half list: the rest of a slot's bin and the next bin of its row,
  // and three bins of the row above (contiguous slots); no pair of two images.
  l.first.assign(members + 1, 0);
  l.partner.clear();
  std::vector<int> candidates;
  for (int by = 0; by < l.nby; ++by)
    for (int bx = 0; bx < l.nbx; ++bx) {
      const int b = bx + l.nbx * by;
      const int row_end = l.start[bx + 1 < l.nbx ? b + 2 : b + 1];
      const bool above = by + 1 < l.nby;
      const int up_begin = above ? l.start[std::max(bx - 1, 0) + l.nbx * (by + 1)] : 0;
      const int up_end = above ? l.start[std::min(bx + 1, l.nbx - 1) + l.nbx * (by + 1) + 1] : 0;
      for (int a = l.start[b]; a < l.start[b + 1]; ++a) {
        const double xa = l.x0[a], ya = l.y0[a];
        const bool a_image = l.image[a] != 0;
        candidates.resize(std::max<std::size_t>(candidates.size(), (row_end - a - 1) + (up_end - up_begin)));
        int found = 0;
        auto gather = [&](int from, int to) {
          for (int c = from; c < to; ++c) {  // branch-free: distance tests mispredict as branches
            const double dx = xa - l.x0[c], dy = ya - l.y0[c];
            candidates[found] = c;
            found += (dx * dx + dy * dy < cut2) & !(a_image && l.image[c] != 0);
          }
        };
        gather(a + 1, row_end);
        gather(up_begin, up_end);
        l.partner.insert(l.partner.end(), candidates.begin(), candidates.begin() + found);
        l.first[a + 1] = static_cast<int>(l.partner.size());
      }
    }
  l.mirror = mirror;
  l.neighbour_builds = neighbor->ncalls;
  l.valid = true;
  ++l.builds;
}

bool FixPcddDrag::refresh_list(Mirror mirror) {
  NeighbourList &l = list_;
  if (!l.valid || l.mirror != mirror) return false;
  // Several ranks: LIGGGHTS's re-neighbouring may have moved atoms between
  // ranks, and the ghosts of a new local atom need not be members.
  if (comm->nprocs > 1 && neighbor->ncalls != l.neighbour_builds) return false;
  double **x = atom->x;
  const double *radius = atom->radius;
  const int members = static_cast<int>(l.tag.size());
  const double limit2 = 0.25 * l.skin * l.skin;
  const double fixed_per_area = morris_quintic_2d_norm(smoothing_length_) * FIXED_UNIT;
  l.atom.resize(members);
  for (auto *v : {&l.px, &l.py, &l.radius, &l.fixed_area, &l.penalty}) v->resize(members);
  for (int s = 0; s < members; ++s) {
    const int i = atom_of_tag(l.tag[s]);
    l.atom[s] = l.image[s] ? -1 : i;
    if (i < 0) {  // removed: keeps its last place and gives nothing
      l.fixed_area[s] = 0.0;
      l.penalty[s] = IMAGE_PENALTY;
      continue;
    }
    if (l.image[s] == 0) {
      const double dx = x[i][0] - l.x0[s], dy = x[i][1] - l.y0[s];
      if (dx * dx + dy * dy > limit2) return false;
      l.px[s] = x[i][0];
      l.py[s] = x[i][1];
      l.penalty[s] = 0.0;
    } else {
      image_position(l.image[s], x[i][0], x[i][1], l.px[s], l.py[s]);
      // an image across the seam is a real particle: its overlaps count
      l.penalty[s] = l.image[s] & MIRRORED ? IMAGE_PENALTY : 0.0;
    }
    l.radius[s] = radius[i];
    l.fixed_area[s] = slab_solid_area(radius[i]) * fixed_per_area;
  }

  // Atoms new to the list (inserted since the build), with their images.
  const int *mask = atom->mask;
  const int nall = member_source_count();
  std::vector<char> &listed = l.listed;
  listed.assign(nall, 0);
  for (int s = 0; s < members; ++s)
    if (l.atom[s] >= 0) listed[l.atom[s]] = 1;
  l.fresh.clear();
  const double reach = 3.0 * smoothing_length_;
  for (int i = 0; i < nall; ++i) {
    if (!(mask[i] & groupbit) || listed[i]) continue;
    const double area = slab_solid_area(radius[i]) * fixed_per_area;
    l.fresh.push_back({x[i][0], x[i][1], radius[i], area, i});
    for_each_image(mirror, x[i][0], x[i][1], reach, [&](double ix, double iy, int) {
      l.fresh.push_back({ix, iy, radius[i], area, -1});
    });
  }
  // Each new member is searched in 3 x 3 bins: beyond a few, a new list is cheaper.
  return static_cast<int>(l.fresh.size()) <= std::max(16, members / 64);
}

// One function of more than 100 lines on purpose: the hot loop of the DEM
// step (a sixth of it on a riser), its pair walk, images and fixed-point
// accumulation kept in one body so that the compiler sees them together.
std::vector<double> FixPcddDrag::kernel_sums(Mirror mirror, double *virtual_count) {
  const int nlocal = atom->nlocal;
  const double h = smoothing_length_, reach = 3.0 * h;
  NeighbourList &l = list_;
  if (l.skin < 0.0) l.skin = skin_fraction_ * reach;
  if (!refresh_list(mirror)) {
    build_list(mirror);
    if (!refresh_list(mirror)) error->one(FLERR, "fix pcdd/drag: a neighbour list just built is out of date");
  }

  if (virtual_count) {
    // The images within the reach of the local atoms' walls (the list holds
    // those within reach + skin).
    double images = 0.0;
    for (int i = 0; i < nlocal; ++i)
      if (atom->mask[i] & groupbit)
        images += for_each_image(mirror, atom->x[i][0], atom->x[i][1], reach, [](double, double, int) {});
    MPI_Allreduce(&images, virtual_count, 1, MPI_DOUBLE, MPI_SUM, world);
  }

  // The list's pairs, branch-free; pairs beyond the reach add zero (the
  // kernel's shape is 0 there). The overlap guard is a maximum of
  // (contact - r) - max_overlap * contact over pairs of real particles:
  // above 0 only if a pair overlaps too much.
  const int members = static_cast<int>(l.tag.size());
  l.sum.assign(members, 0);
  const double inv_h = 1.0 / h, guard = max_overlap_;
  const double *px = l.px.data(), *py = l.py.data(), *prad = l.radius.data(), *fa = l.fixed_area.data(),
               *penalty = l.penalty.data();
  const int *partner = l.partner.data();
  std::int64_t *sum = l.sum.data();
  double excess = -HUGE_VAL;
  for (int a = 0; a < members; ++a) {
    const double xa = px[a], ya = py[a], ra = prad[a], fa_a = fa[a], pen_a = penalty[a];
    std::int64_t sum_a = 0;
    double excess_a = -HUGE_VAL;
    int k = l.first[a];
    const int end = l.first[a + 1];
#ifdef LIGGFOAM_AVX2_PAIRS
    if (HAS_AVX2)
      k = kernel_pairs_avx2(k, end, partner, px, py, prad, fa, penalty, xa, ya, ra, fa_a, pen_a, inv_h, guard, sum_a,
                            sum, excess_a);
#endif
#ifdef __SSE2__
    // Two pairs at a time: the same operations in the same order as the
    // scalar loop below (IEEE mul, add, sqrt, max), so the same bits.
    {
      const __m128d vxa = _mm_set1_pd(xa), vya = _mm_set1_pd(ya), vinv_h = _mm_set1_pd(inv_h);
      const __m128d zero = _mm_setzero_pd(), three = _mm_set1_pd(3.0), two = _mm_set1_pd(2.0),
                    one = _mm_set1_pd(1.0), six = _mm_set1_pd(6.0), fifteen = _mm_set1_pd(15.0);
      const __m128d vra = _mm_set1_pd(ra), vguard = _mm_set1_pd(guard), vpen_a = _mm_set1_pd(pen_a);
      __m128d vexcess = _mm_set1_pd(excess_a);
      auto p5 = [zero](__m128d v) {
        v = _mm_max_pd(v, zero);
        const __m128d v2 = _mm_mul_pd(v, v);
        return _mm_mul_pd(_mm_mul_pd(v2, v2), v);
      };
      for (; k + 1 < end; k += 2) {
        const int b0 = partner[k], b1 = partner[k + 1];
        const __m128d dx = _mm_sub_pd(vxa, _mm_set_pd(px[b1], px[b0]));
        const __m128d dy = _mm_sub_pd(vya, _mm_set_pd(py[b1], py[b0]));
        const __m128d r = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)));
        const __m128d q = _mm_mul_pd(r, vinv_h);
        const __m128d w = _mm_add_pd(_mm_sub_pd(p5(_mm_sub_pd(three, q)), _mm_mul_pd(six, p5(_mm_sub_pd(two, q)))),
                                     _mm_mul_pd(fifteen, p5(_mm_sub_pd(one, q))));
        double wk[2];
        _mm_storeu_pd(wk, w);
        sum_a += fixed(wk[0] * fa[b0]) + fixed(wk[1] * fa[b1]);
        sum[b0] += fixed(wk[0] * fa_a);
        sum[b1] += fixed(wk[1] * fa_a);
        const __m128d contact = _mm_add_pd(vra, _mm_set_pd(prad[b1], prad[b0]));
        const __m128d e = _mm_add_pd(_mm_add_pd(_mm_sub_pd(_mm_sub_pd(contact, r), _mm_mul_pd(vguard, contact)), vpen_a),
                                     _mm_set_pd(penalty[b1], penalty[b0]));
        vexcess = _mm_max_pd(vexcess, e);
      }
      double ek[2];
      _mm_storeu_pd(ek, vexcess);
      excess_a = std::max(ek[0], ek[1]);  // with the AVX2 part's, if any
    }
#endif
    for (; k < end; ++k) {
      const int b = partner[k];
      const double r = distance(xa - px[b], ya - py[b]);
      const double w = morris_quintic_2d_shape(r * inv_h);
      sum_a += fixed(w * fa[b]);
      sum[b] += fixed(w * fa_a);
      const double contact = ra + prad[b];
      const double e = (contact - r) - guard * contact + pen_a + penalty[b];
      excess_a = e > excess_a ? e : excess_a;
    }
    sum[a] += sum_a;
    excess = std::max(excess, excess_a);
  }

  // The new members against the slots of their 3 x 3 bins and each other.
  const int fresh = static_cast<int>(l.fresh.size());
  std::vector<std::int64_t> fresh_sum(fresh, 0);
  for (int m = 0; m < fresh; ++m) {
    const FreshMember &f = l.fresh[m];
    const int b = l.bin_of(f.x, f.y), bx = b % l.nbx, by = b / l.nbx;
    for (int cy = std::max(by - 1, 0); cy <= std::min(by + 1, l.nby - 1); ++cy)
      for (int s = l.start[std::max(bx - 1, 0) + l.nbx * cy]; s < l.start[std::min(bx + 1, l.nbx - 1) + l.nbx * cy + 1];
           ++s) {
        if (f.atom < 0 && l.image[s] != 0) continue;
        const double r = distance(f.x - px[s], f.y - py[s]);
        const double w = morris_quintic_2d_shape(r * inv_h);
        fresh_sum[m] += fixed(w * fa[s]);
        sum[s] += fixed(w * f.fixed_area);
        const double contact = f.radius + prad[s];
        excess = std::max(excess, (contact - r) - guard * contact + (f.atom < 0 ? IMAGE_PENALTY : 0.0) + penalty[s]);
      }
    for (int o = m + 1; o < fresh; ++o) {
      const FreshMember &g = l.fresh[o];
      if (f.atom < 0 && g.atom < 0) continue;
      const double r = distance(f.x - g.x, f.y - g.y);
      const double w = morris_quintic_2d_shape(r * inv_h);
      fresh_sum[m] += fixed(w * g.fixed_area);
      fresh_sum[o] += fixed(w * f.fixed_area);
      const double contact = f.radius + g.radius;
      excess = std::max(excess, (contact - r) - guard * contact +
                                    (f.atom < 0 || g.atom < 0 ? IMAGE_PENALTY : 0.0));
    }
  }

  const double self = morris_quintic_2d_shape(0.0);
  std::vector<double> sums(nlocal, 0.0);
  for (int s = 0; s < members; ++s) {
    const int i = l.atom[s];
    if (i >= 0 && i < nlocal) sums[i] = static_cast<double>(sum[s] + fixed(self * fa[s])) / FIXED_UNIT;
  }
  for (int m = 0; m < fresh; ++m) {
    const int i = l.fresh[m].atom;
    if (i >= 0 && i < nlocal)
      sums[i] = static_cast<double>(fresh_sum[m] + fixed(self * l.fresh[m].fixed_area)) / FIXED_UNIT;
  }
  if (excess > 0.0) stop_at_worst_overlap();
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
