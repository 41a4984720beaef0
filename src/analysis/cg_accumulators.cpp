// Owns: the sampling loops (grain membership, bilinear weights, branch splitting), one form per ISA (forms()),
// merging and saving the sums (their walk). Not here: the mean fields and stresses computed from them (derived_fields).
#include "analysis/cg_accumulators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace dem::analysis {
namespace {

// static_cast<int>(std::floor(u)) for |u| < 2^31, without the branches of SSE2's floor.
inline int floor_int(double u) {
  const int t = static_cast<int>(u);  // toward zero
  return t - (u < static_cast<double>(t));
}

// c ? a : b by a mask: GCC turns the plain form into a jump, and the contact split's conditions are data (each
// mispredicts about every other time).
template <class T>
inline T select_int(bool c, T a, T b) {
  return b ^ ((a ^ b) & (T{0} - static_cast<T>(c)));
}

// Where the three pieces [0, t1], [t1, t2], [t2, 1] of a branch from bin (i, j) to (i + ni, j + nj),
// |ni|, |nj| <= 1, go in the contact block: their bins, or sink + k for an empty piece or one outside the grid
// (the walk skips both).
inline void piece_bins(const BinGrid& g, int i, int j, int ni, int nj, bool x_first, const double frac[3],
                       std::size_t sink, std::size_t at[3]) {
  const unsigned nx = static_cast<unsigned>(g.nx), ny = static_cast<unsigned>(g.ny);
  const unsigned ix = static_cast<unsigned>(i - g.k_min), iy = static_cast<unsigned>(j - g.l_min);
  const unsigned ixb = static_cast<unsigned>(i + ni - g.k_min), iyb = static_cast<unsigned>(j + nj - g.l_min);
  if ((ix < nx) & (iy < ny) & (ixb < nx) & (iyb < ny)) [[likely]] {
    // Both ends inside, so the middle bin too: the start bin and offsets.
    const std::ptrdiff_t b0 = static_cast<std::ptrdiff_t>(iy) * nx + ix, row = nx;
    const std::ptrdiff_t bin[3] = {b0, b0 + select_int<std::ptrdiff_t>(x_first, ni, nj * row), b0 + ni + nj * row};
    for (int k = 0; k < 3; ++k) at[k] = select_int(frac[k] > 0.0, static_cast<std::size_t>(bin[k]), sink + k);
  } else {
    const int bi[3] = {i, select_int(x_first, i + ni, i), i + ni}, bj[3] = {j, select_int(x_first, j, j + nj), j + nj};
    for (int k = 0; k < 3; ++k) {
      const unsigned kx = static_cast<unsigned>(bi[k] - g.k_min), ky = static_cast<unsigned>(bj[k] - g.l_min);
      const bool in = (frac[k] > 0.0) & (kx < nx) & (ky < ny);
      at[k] = select_int(in, static_cast<std::size_t>(ky) * nx + kx, sink + k);
    }
  }
}

}  // namespace

void CgAccumulators::reset(const BinGrid& g) {
  grid = g;
  samples = 0;
  grain_.assign(g.size() * kGrainScalars, 0.0);
  contact_.assign((g.size() + kSinkBins) * kContactScalars, 0.0);
  quad_.assign(g.size() * kQuadPerBin, 0.0);
}

std::vector<double> CgAccumulators::scalar_array(int k) const {
  std::vector<double> out(grid.size());
  for (std::size_t b = 0; b < out.size(); ++b) out[b] = sum(k, b);
  return out;
}

std::vector<double> CgAccumulators::quad_array() const {
  return std::vector<double>(quad_.begin(), quad_.begin() + grid.size() * kQuadPerBin);
}

void CgAccumulators::set_scalar_array(int k, const std::vector<double>& v) {
  if (v.size() != grid.size()) throw std::runtime_error("analysis: scalar array does not match the grid");
  for (std::size_t b = 0; b < v.size(); ++b) {
    if (k < kGrainScalars) grain_[b * kGrainScalars + k] = v[b];
    else contact_[b * kContactScalars + (k - kGrainScalars)] = v[b];
  }
}

void CgAccumulators::set_quad_array(const std::vector<double>& v) {
  if (v.size() != grid.size() * kQuadPerBin) throw std::runtime_error("analysis: quadrant array does not match the grid");
  std::copy(v.begin(), v.end(), quad_.begin());
}

void CgAccumulators::add_grain(double x, double y, double ux, double uy, double radius, double mass) {
  const double inv_w = 1.0 / grid.w;
  // u = x/w + 1/2: bin edges at integer u, so floor(u) is the Heaviside bin and u - floor(u) - 1/2 in
  // [-1/2, 1/2) the position inside it, in bin units.
  const double u = x * inv_w + 0.5, v = y * inv_w + 0.5;
  const int ku = floor_int(u), kv = floor_int(v);
  const double fu = ku, fv = kv;
  const int ix = ku - grid.k_min, iy = kv - grid.l_min;
  if (ix < 0 || ix >= grid.nx || iy < 0 || iy >= grid.ny) return;
  add_grain_in(grid.index(ix, iy), u, v, fu, fv, ux, uy, radius, mass);
}

inline void CgAccumulators::add_grain_in(std::size_t b, double u, double v, double fu, double fv, double ux, double uy,
                                  double radius, double mass) {
  double* d = grain_.data() + b * kGrainScalars;
  const double mux = mass * ux, muy = mass * uy;
  d[kCount] += 1.0;
  d[kArea] += std::numbers::pi * radius * radius;
  d[kUx] += ux;
  d[kUy] += uy;
  d[kMass] += mass;
  d[kMux] += mux;
  d[kMuy] += muy;
  d[kMuxux] += mux * ux;
  d[kMuxuy] += mux * uy;
  d[kMuyuy] += muy * uy;
  // The quadrant fixes the interpolation cell (the four bin centres around the grain).
  const double xi = u - fu - 0.5, eta = v - fv - 0.5;
  const int qx = xi >= 0.0 ? 1 : 0, qy = eta >= 0.0 ? 1 : 0;
  const double sx = qx ? xi : 1.0 + xi, sy = qy ? eta : 1.0 + eta;  // from the left / lower node, in [0, 1)
  const double wx[2] = {1.0 - sx, sx}, wy[2] = {1.0 - sy, sy};
  const double wa[4] = {wx[0] * wy[0], wx[1] * wy[0], wx[0] * wy[1], wx[1] * wy[1]};
  double* q = quad_.data() + b * kQuadPerBin + (qx + 2 * qy) * kQuadPerQuadrant;
  for (int k = 0; k < kQuadPairs; ++k) q[k] += mass * wa[kQuadPairNodes[k][0]] * wa[kQuadPairNodes[k][1]];
  for (int a = 0; a < 4; ++a) {
    q[kQuadPairs + 2 * a] += wa[a] * mux;
    q[kQuadPairs + 2 * a + 1] += wa[a] * muy;
  }
}

void CgAccumulators::add_branch(double ax, double ay, double bx, double by, double fx, double fy) {
  split_branch(ax, ay, bx, by, fx, fy, 1.0 / grid.w, grid.size());
}

// A branch shorter than a bin crosses at most one column edge and one row edge: three pieces, split with
// selects instead of the walk's loop and its data-dependent branches (they mispredict on every other
// contact). Longer ones (bins narrower than a grain) take the walk. The arithmetic is the walk's, so the
// pieces are the same to the last bit: t of the column edge (2 when none) and of the row edge, the first
// crossing first (ties: the column edge), each t clamped to [t_before, 1].
inline void CgAccumulators::split_branch(double ax, double ay, double bx, double by, double fx, double fy,
                                         double inv_w, std::size_t sink) {
  // Bin units u = x/w + 1/2, where bin edges are the integers (as in add_branch_walk).
  const double ua = ax * inv_w + 0.5, va = ay * inv_w + 0.5, ub = bx * inv_w + 0.5, vb = by * inv_w + 0.5;
  const int i = floor_int(ua), j = floor_int(va), ib = floor_int(ub), jb = floor_int(vb);
  const int ni = ib - i, nj = jb - j;
  if (static_cast<unsigned>(ni + 1) > 2u || static_cast<unsigned>(nj + 1) > 2u) [[unlikely]] {
    add_branch_walk(ax, ay, bx, by, fx, fy);
    return;
  }
  const double dx = bx - ax, dy = by - ay;
  const double c[kContactScalars] = {fx * dx, fx * dy, fy * dx, fy * dy};  // cxx, cxy, cyx, cyy
  const bool cx = ni != 0, cy = nj != 0;
  const double du = ub - ua, dv = vb - va;
  // Both quotients always (a 0/0 where there is no crossing is selected away).
  const double qx = (static_cast<double>(i + (ni > 0)) - ua) / du, qy = (static_cast<double>(j + (nj > 0)) - va) / dv;
  const double tx = cx ? qx : 2.0, ty = cy ? qy : 2.0;
  const bool x_first = cx & (!cy | (tx <= ty));
  const double t1 = std::min(1.0, std::max(0.0, x_first ? tx : ty));
  const double t2 = std::min(1.0, std::max(t1, x_first ? ty : tx));
  // Pieces: [0, t1] in the start bin, [t1, t2] in the bin after the first edge, [t2, 1] in the end bin.
  const double frac[3] = {t1, t2 - t1, 1.0 - t2};
  std::size_t at[3];
  piece_bins(grid, i, j, ni, nj, x_first, frac, sink, at);
  for (int k = 0; k < 3; ++k) {
    double* d = contact_.data() + at[k] * kContactScalars;
    for (int s = 0; s < kContactScalars; ++s) d[s] += frac[k] * c[s];
  }
}

std::size_t CgAccumulators::split_pairs(const ParticleArrays& p, const std::vector<PairContact>& pairs, double inv_w) {
  const std::size_t nb = grid.size();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairContact& c = pairs[k];
    split_branch(p.x[c.j], p.y[c.j], p.x[c.i], p.y[c.i], c.fx, c.fy, inv_w, nb + 3 * (k & 3));
  }
  return pairs.size();
}

#if defined(__x86_64__) && defined(__GNUC__)
namespace {

// f (x) b of four lanes as one vector each, cl[l] = (cxx, cxy, cyx, cyy) of lane l: a 4 x 4 transpose.
__attribute__((target("avx2"))) inline void branch_tensors(__m256d fx, __m256d fy, __m256d dx, __m256d dy,
                                                          __m256d cl[4]) {
  const __m256d vxx = _mm256_mul_pd(fx, dx), vxy = _mm256_mul_pd(fx, dy);
  const __m256d vyx = _mm256_mul_pd(fy, dx), vyy = _mm256_mul_pd(fy, dy);
  const __m256d lo01 = _mm256_unpacklo_pd(vxx, vxy), hi01 = _mm256_unpackhi_pd(vxx, vxy);  // (xx0 xy0 xx2 xy2), (xx1 xy1 xx3 xy3)
  const __m256d lo23 = _mm256_unpacklo_pd(vyx, vyy), hi23 = _mm256_unpackhi_pd(vyx, vyy);
  cl[0] = _mm256_permute2f128_pd(lo01, lo23, 0x20);
  cl[1] = _mm256_permute2f128_pd(hi01, hi23, 0x20);
  cl[2] = _mm256_permute2f128_pd(lo01, lo23, 0x31);
  cl[3] = _mm256_permute2f128_pd(hi01, hi23, 0x31);
}

// The pieces of four contacts, k .. k + 3, into the contact block in lane order, as split_branch deposits them:
// lane l starts in bin (i[l], j[l]), steps (ni[l], nj[l]), crosses at t1[l], t2[l], the column edge first where
// bit l of x_first is set.
__attribute__((target("avx2"))) inline void deposit_four(double* contact, const BinGrid& g, std::size_t k,
                                                        std::size_t nb, __m256d t1, __m256d t2, __m128i i,
                                                        __m128i j, __m128i ni, __m128i nj, int x_first,
                                                        const __m256d cl[4]) {
  alignas(32) double t1s[4], t2s[4];
  alignas(16) int is[4], js[4], nis[4], njs[4];
  _mm256_store_pd(t1s, t1);
  _mm256_store_pd(t2s, t2);
  _mm_store_si128(reinterpret_cast<__m128i*>(is), i);
  _mm_store_si128(reinterpret_cast<__m128i*>(js), j);
  _mm_store_si128(reinterpret_cast<__m128i*>(nis), ni);
  _mm_store_si128(reinterpret_cast<__m128i*>(njs), nj);
  for (int l = 0; l < 4; ++l) {
    const double frac[3] = {t1s[l], t2s[l] - t1s[l], 1.0 - t2s[l]};
    std::size_t at[3];
    piece_bins(g, is[l], js[l], nis[l], njs[l], (x_first >> l) & 1, frac, nb + 3 * ((k + l) & 3), at);
    for (int m = 0; m < 3; ++m) {
      double* dst = contact + at[m] * CgAccumulators::kContactScalars;
      _mm256_storeu_pd(dst, _mm256_add_pd(_mm256_loadu_pd(dst), _mm256_mul_pd(_mm256_set1_pd(frac[m]), cl[l])));
    }
  }
}

}  // namespace

// The avx2 form. Four pair contacts at a time: split_branch's arithmetic on four lanes of AVX2 (no FMA, so every
// lane has split_branch's bits), then each contact's pieces deposited in log order as split_branch deposits them.
// A group with a branch longer than a bin step goes through split_branch contact by contact. Returns how many
// contacts it added (a multiple of four); the caller adds the rest.
__attribute__((target("avx2"))) std::size_t CgAccumulators::split_pairs_avx2(const ParticleArrays& p,
                                                                            const std::vector<PairContact>& pairs,
                                                                            double inv_w) {
  const std::size_t n = pairs.size() & ~std::size_t{3}, nb = grid.size();
  const __m256d iw = _mm256_set1_pd(inv_w), half = _mm256_set1_pd(0.5), one = _mm256_set1_pd(1.0);
  const __m256d zero = _mm256_setzero_pd(), two = _mm256_set1_pd(2.0);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m128i one_i = _mm_set1_epi32(1);
  for (std::size_t k = 0; k < n; k += 4) {
    const PairContact* c = pairs.data() + k;
    // Lane l is contact k + l; the segment runs from j to i.
    const __m256d ax = _mm256_set_pd(p.x[c[3].j], p.x[c[2].j], p.x[c[1].j], p.x[c[0].j]);
    const __m256d ay = _mm256_set_pd(p.y[c[3].j], p.y[c[2].j], p.y[c[1].j], p.y[c[0].j]);
    const __m256d bx = _mm256_set_pd(p.x[c[3].i], p.x[c[2].i], p.x[c[1].i], p.x[c[0].i]);
    const __m256d by = _mm256_set_pd(p.y[c[3].i], p.y[c[2].i], p.y[c[1].i], p.y[c[0].i]);
    const __m256d ua = _mm256_add_pd(_mm256_mul_pd(ax, iw), half), va = _mm256_add_pd(_mm256_mul_pd(ay, iw), half);
    const __m256d ub = _mm256_add_pd(_mm256_mul_pd(bx, iw), half), vb = _mm256_add_pd(_mm256_mul_pd(by, iw), half);
    const __m256d fua = _mm256_floor_pd(ua), fva = _mm256_floor_pd(va);
    const __m256d fub = _mm256_floor_pd(ub), fvb = _mm256_floor_pd(vb);
    const __m128i ki = _mm256_cvttpd_epi32(fua), kj = _mm256_cvttpd_epi32(fva);
    const __m128i ni = _mm_sub_epi32(_mm256_cvttpd_epi32(fub), ki), nj = _mm_sub_epi32(_mm256_cvttpd_epi32(fvb), kj);
    const __m128i far = _mm_or_si128(_mm_cmpgt_epi32(_mm_abs_epi32(ni), one_i), _mm_cmpgt_epi32(_mm_abs_epi32(nj), one_i));
    if (!_mm_testz_si128(far, far)) [[unlikely]] {
      for (std::size_t l = k; l < k + 4; ++l)
        split_branch(p.x[pairs[l].j], p.y[pairs[l].j], p.x[pairs[l].i], p.y[pairs[l].i], pairs[l].fx, pairs[l].fy,
                     inv_w, nb + 3 * (l & 3));
      continue;
    }
    const __m256d fx = _mm256_set_pd(c[3].fx, c[2].fx, c[1].fx, c[0].fx);
    const __m256d fy = _mm256_set_pd(c[3].fy, c[2].fy, c[1].fy, c[0].fy);
    __m256d cl[4];
    branch_tensors(fx, fy, _mm256_sub_pd(bx, ax), _mm256_sub_pd(by, ay), cl);
    const __m256d cxm = _mm256_cmp_pd(fub, fua, _CMP_NEQ_UQ), cym = _mm256_cmp_pd(fvb, fva, _CMP_NEQ_UQ);
    const __m256d ex = _mm256_add_pd(fua, _mm256_and_pd(_mm256_cmp_pd(fub, fua, _CMP_GT_OQ), one));
    const __m256d ey = _mm256_add_pd(fva, _mm256_and_pd(_mm256_cmp_pd(fvb, fva, _CMP_GT_OQ), one));
    const __m256d qx = _mm256_div_pd(_mm256_sub_pd(ex, ua), _mm256_sub_pd(ub, ua));
    const __m256d qy = _mm256_div_pd(_mm256_sub_pd(ey, va), _mm256_sub_pd(vb, va));
    const __m256d tx = _mm256_blendv_pd(two, qx, cxm), ty = _mm256_blendv_pd(two, qy, cym);
    // x_first = cx & (!cy | tx <= ty)
    const __m256d xf = _mm256_and_pd(cxm, _mm256_or_pd(_mm256_xor_pd(cym, all), _mm256_cmp_pd(tx, ty, _CMP_LE_OQ)));
    const __m256d first = _mm256_blendv_pd(ty, tx, xf), second = _mm256_blendv_pd(tx, ty, xf);
    const __m256d t1 = _mm256_min_pd(_mm256_max_pd(first, zero), one);   // min_of(1, max_of(0, first))
    const __m256d t2 = _mm256_min_pd(_mm256_max_pd(second, t1), one);    // min_of(1, max_of(t1, second))
    deposit_four(contact_.data(), grid, k, nb, t1, t2, ki, kj, ni, nj, _mm256_movemask_pd(xf), cl);
  }
  return n;
}

// The grain pass compiled for AVX2 (no FMA: the same bits), where the quadrant sums' updates take half the
// instructions.
__attribute__((target("avx2"))) void CgAccumulators::grain_pass_avx2(const ParticleArrays& p, double inv_w) {
  grain_pass(p, inv_w);
}
#endif

void CgAccumulators::add_branch_walk(double ax, double ay, double bx, double by, double fx, double fy) {
  const double dx = bx - ax, dy = by - ay;
  const double cxx = fx * dx, cxy = fx * dy, cyx = fy * dx, cyy = fy * dy;
  const double inv_w = 1.0 / grid.w;
  // Grid traversal (Amanatides & Woo) in bin units u = x/w + 1/2, where bin edges are the integers: walk
  // from a's bin to b's, crossing the edge whose parameter t is next, and give each piece its length share.
  const double ua = ax * inv_w + 0.5, va = ay * inv_w + 0.5, ub = bx * inv_w + 0.5, vb = by * inv_w + 0.5;
  int i = static_cast<int>(std::floor(ua)), j = static_cast<int>(std::floor(va));
  const int ib = static_cast<int>(std::floor(ub)), jb = static_cast<int>(std::floor(vb));
  int nx_left = std::abs(ib - i), ny_left = std::abs(jb - j);
  const int si = ib > i ? 1 : -1, sj = jb > j ? 1 : -1;
  const double du = ub - ua, dv = vb - va;
  double tx = nx_left ? ((si > 0 ? i + 1 : i) - ua) / du : 2.0, dtx = nx_left ? 1.0 / std::fabs(du) : 0.0;
  double ty = ny_left ? ((sj > 0 ? j + 1 : j) - va) / dv : 2.0, dty = ny_left ? 1.0 / std::fabs(dv) : 0.0;
  double t0 = 0.0;
  auto deposit = [&](double frac) {
    const int ix = i - grid.k_min, iy = j - grid.l_min;
    if (frac <= 0.0 || ix < 0 || ix >= grid.nx || iy < 0 || iy >= grid.ny) return;
    double* d = contact_.data() + grid.index(ix, iy) * kContactScalars;
    d[0] += frac * cxx;
    d[1] += frac * cxy;
    d[2] += frac * cyx;
    d[3] += frac * cyy;
  };
  while (nx_left + ny_left > 0) {
    const bool step_x = nx_left > 0 && (ny_left == 0 || tx <= ty);
    const double t1 = std::min(1.0, std::max(t0, step_x ? tx : ty));
    deposit(t1 - t0);
    t0 = t1;
    if (step_x) { i += si; tx += dtx; --nx_left; }
    else { j += sj; ty += dty; --ny_left; }
  }
  deposit(1.0 - t0);
}

inline void CgAccumulators::grain_pass(const ParticleArrays& p, double inv_w) {
  const std::size_t n = p.size();
  // The grains in array order (the cell order of the last list build, so bins come two or three rows at a
  // time), each grain's sums prefetched kPrefetchAhead grains ahead: its grain-block line(s) and the three
  // lines of its quadrant. The hardware prefetchers do not follow this pattern; these misses were most of
  // the sample's time.
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kPrefetchAhead < n) {
      const std::size_t a = i + kPrefetchAhead;
      const double u = p.x[a] * inv_w + 0.5, v = p.y[a] * inv_w + 0.5;
      const int ku = floor_int(u), kv = floor_int(v);
      const unsigned ix = static_cast<unsigned>(ku - grid.k_min), iy = static_cast<unsigned>(kv - grid.l_min);
      const bool in = (ix < static_cast<unsigned>(grid.nx)) & (iy < static_cast<unsigned>(grid.ny));
      const std::size_t b = select_int(in, static_cast<std::size_t>(iy) * grid.nx + ix, std::size_t{0});
      const int q = (u - ku >= 0.5) + 2 * (v - kv >= 0.5);
      const char* g = reinterpret_cast<const char*>(grain_.data() + b * kGrainScalars);
      const char* qs = reinterpret_cast<const char*>(quad_.data() + b * kQuadPerBin + q * kQuadPerQuadrant);
      __builtin_prefetch(g, 1, 3);
      __builtin_prefetch(g + kGrainScalars * sizeof(double) - 1, 1, 3);
      __builtin_prefetch(qs, 1, 3);
      __builtin_prefetch(qs + 64, 1, 3);
      __builtin_prefetch(qs + 128, 1, 3);  // 144 bytes always span three lines
    }
    const double u = p.x[i] * inv_w + 0.5, v = p.y[i] * inv_w + 0.5;
    const int ku = floor_int(u), kv = floor_int(v);
    const int ix = ku - grid.k_min, iy = kv - grid.l_min;
    if (ix < 0 || ix >= grid.nx || iy < 0 || iy >= grid.ny) continue;
    add_grain_in(grid.index(ix, iy), u, v, ku, kv, p.vx[i], p.vy[i], p.radius[i], p.mass[i]);
  }
}


// The kernels' kind of table (kernels/registry.cpp): best first, the first this CPU runs is the one used. Every
// form gives the same sums to the last bit (AnalysisOracle.EveryFormIsThePlainGrainLoopAndTheWalkBitForBit).
// Measured (bench sample/run_pile_N10920, CPU time, Zen 5): the plain form alone takes 1.44x (cold) to 1.62x (hot)
// a sample, an SSE2 split 1.2x; not kept, as only an x86 CPU without AVX2 would run it (~0.6 % of a run's time).
std::span<const CgAccumulators::Form> CgAccumulators::forms() {
  static constexpr Form kForms[] = {
#if defined(__x86_64__) && defined(__GNUC__)
      {"avx2", isa::kAvx2Fma, &CgAccumulators::grain_pass_avx2, &CgAccumulators::split_pairs_avx2},
#endif
      {"plain", 0, &CgAccumulators::grain_pass, &CgAccumulators::split_pairs},
  };
  return kForms;
}

bool CgAccumulators::Form::runs_here() const { return (required_isa & ~cpu_isa()) == 0; }

const CgAccumulators::Form& CgAccumulators::best_form() {
  static const Form& best = *std::find_if(forms().begin(), forms().end(), [](const Form& f) { return f.runs_here(); });
  return best;
}

void CgAccumulators::add_sample(const ParticleArrays& p, const std::vector<PairContact>& pairs,
                                const std::vector<WallContact>& walls) {
  add_sample(p, pairs, walls, best_form());
}

void CgAccumulators::add_sample(const ParticleArrays& p, const std::vector<PairContact>& pairs,
                                const std::vector<WallContact>& walls, const Form& form) {
  const std::size_t nb = grid.size();
  const double inv_w = 1.0 / grid.w;
  (this->*form.grain_pass)(p, inv_w);
  // The contact block (32 B a bin, ~400 KB at D = 14) fetched in one forward sweep before the contacts come
  // to it in their own order.
  {
    const char* c0 = reinterpret_cast<const char*>(contact_.data());
    const std::size_t bytes = nb * kContactScalars * sizeof(double);
    for (std::size_t off = 0; off < bytes; off += 64) __builtin_prefetch(c0 + off, 1, 3);
  }
  // f_ij (x) (x_i - x_j): the segment runs from j to i; f_iw (x) (x_i - c): from the contact point to the
  // centre. Consecutive contacts take turns among four sets of sink bins, so their empty pieces do not wait on
  // each other's additions.
  std::size_t k = (this->*form.split_pairs)(p, pairs, inv_w);
  for (; k < pairs.size(); ++k) {
    const PairContact& c = pairs[k];
    split_branch(p.x[c.j], p.y[c.j], p.x[c.i], p.y[c.i], c.fx, c.fy, inv_w, nb + 3 * (k & 3));
  }
  for (const WallContact& c : walls)
    split_branch(c.cx, c.cy, p.x[c.i], p.y[c.i], c.fx, c.fy, inv_w, nb + 3 * (k++ & 3));
  ++samples;
}

void CgAccumulators::grow_to(const BinGrid& taller) {
  if (!grid.compatible(taller) || taller.ny < grid.ny)
    throw std::runtime_error("analysis: cannot regrid accumulators onto an incompatible grid");
  if (taller.ny == grid.ny) return;
  // Row-major (iy, ix) with the same nx: the old data is a prefix of each new block (the sinks are not kept).
  grain_.resize(taller.size() * kGrainScalars, 0.0);
  contact_.resize(grid.size() * kContactScalars);
  contact_.resize((taller.size() + kSinkBins) * kContactScalars, 0.0);
  quad_.resize(taller.size() * kQuadPerBin, 0.0);
  grid = taller;
}

void CgAccumulators::merge(const CgAccumulators& o) {
  if (!grid.compatible(o.grid)) throw std::runtime_error("analysis: merging accumulators of different grids");
  if (o.grid.ny > grid.ny) grow_to(o.grid);
  // o's rows are a prefix of each block
  const std::size_t nb = o.grid.size();
  for (std::size_t j = 0; j < nb * kGrainScalars; ++j) grain_[j] += o.grain_[j];
  for (std::size_t j = 0; j < nb * kContactScalars; ++j) contact_[j] += o.contact_[j];
  for (std::size_t j = 0; j < nb * kQuadPerBin; ++j) quad_[j] += o.quad_[j];
  samples += o.samples;
}

// Saved block by block (the bins' sums in memory order; the contact block's sink bins are never read, so not
// saved). A grid the file cannot hold is refused before anything is allocated.
template <class V>
void CgAccumulators::walk(V& v) {
  v.value("bin width", grid.w);
  v.value("first column", grid.k_min);
  v.value("columns", grid.nx);
  v.value("first row", grid.l_min);
  v.value("rows", grid.ny);
  v.value("silo width", grid.width);
  v.value("orifice width", grid.orifice_width);
  v.value("exit depth", grid.exit_depth);
  v.value("hopper angle", grid.hopper_angle);
  v.value("samples", samples);
  if constexpr (V::kLoading) {
    constexpr int kMaxSide = 1 << 20;  // [bins] far beyond any silo's grid
    if (!(grid.w > 0.0) || !std::isfinite(grid.w) || grid.nx <= 0 || grid.ny <= 0 || grid.nx > kMaxSide ||
        grid.ny > kMaxSide || grid.k_min < -kMaxSide || grid.k_min > kMaxSide || grid.l_min < -kMaxSide ||
        grid.l_min > kMaxSide)
      v.fail("implausible grid (" + std::to_string(grid.nx) + " x " + std::to_string(grid.ny) + " bins)");
    if (samples < 0) v.fail("negative sample count");
    v.need("bin sums", grid.size(), kStride * sizeof(double));
    const int64_t n = samples;
    reset(grid);
    samples = n;
  }
  v.span("grain sums", grain_.data(), grid.size() * kGrainScalars);
  v.span("contact sums", contact_.data(), grid.size() * kContactScalars);
  v.span("quadrant sums", quad_.data(), grid.size() * kQuadPerBin);
}
template void CgAccumulators::walk(StateWriter&);
template void CgAccumulators::walk(StateReader&);

}  // namespace dem::analysis
