// Owns: the AVX2 stages of the two-pass pipeline (4 doubles per register): distance pass compacted
// through a permutation table, full-lane force pass. Not here: blocks, threads, accumulation, the log
// (pair_pipeline.cpp): no STL in this file.
//
// Changes relative to the reference (scalar.cpp), same arithmetic otherwise:
//  - candidates streamed 4 at a time across grains, their grains read by four scalar loads per vector (load4:
//    cheaper than vgatherdpd on AMD Zen); touching ones compacted by a 16-entry permutation
//    table (AVX2 has no compress instruction), stored with full-width stores
//  - the force pass is simd_force_pass.hpp's (the force law of contact_model.hpp over the wide operations of
//    Wide below, in the same operation order, FMA contraction off): each contact's force is bitwise the
//    reference's (the equivalence test holds it to that)
//  - eta_n = normal_damping(m_eff) read per list entry (the pipeline keeps it from one list build to the
//    next) instead of two mass gathers, a division and a square root per contact
// compute_fast (the fast tier, avx*_fast): the same distance pass, which also keeps each contact's radii, and the
// force pass of fast_force_pass.hpp (FMA, one division per normal and one per F_t): a few ulp from the reference.
// Names: rsq = |x_i - x_j|^2, rsum = r_i + r_j, m_eff = m_i m_j / (m_i + m_j), w_sum = w_i r_i + w_j r_j.
#pragma GCC optimize("fp-contract=off")
// GCC 12 flags the gathers' unused source operand (an intrinsics-header false positive)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include "kernels/fast_force_pass.hpp"
#include "kernels/pair_pipeline.hpp"
#include "kernels/simd_force_pass.hpp"

namespace dem::kernels::avx2 {
namespace {

// kCompressPd[m]: 32-bit lane pairs that move the doubles selected by mask m to the front
alignas(32) constexpr int32_t kCompressPd[16][8] = {
    {0, 1, 0, 1, 0, 1, 0, 1}, {0, 1, 0, 1, 0, 1, 0, 1}, {2, 3, 0, 1, 0, 1, 0, 1}, {0, 1, 2, 3, 0, 1, 0, 1},
    {4, 5, 0, 1, 0, 1, 0, 1}, {0, 1, 4, 5, 0, 1, 0, 1}, {2, 3, 4, 5, 0, 1, 0, 1}, {0, 1, 2, 3, 4, 5, 0, 1},
    {6, 7, 0, 1, 0, 1, 0, 1}, {0, 1, 6, 7, 0, 1, 0, 1}, {2, 3, 6, 7, 0, 1, 0, 1}, {0, 1, 2, 3, 6, 7, 0, 1},
    {4, 5, 6, 7, 0, 1, 0, 1}, {0, 1, 4, 5, 6, 7, 0, 1}, {2, 3, 4, 5, 6, 7, 0, 1}, {0, 1, 2, 3, 4, 5, 6, 7},
};
// kCompressEpi32[m]: the same for four 32-bit indices (lanes 4..7 unused)
alignas(32) constexpr int32_t kCompressEpi32[16][8] = {
    {0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}, {1, 0, 0, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0, 0, 0},
    {2, 0, 0, 0, 0, 0, 0, 0}, {0, 2, 0, 0, 0, 0, 0, 0}, {1, 2, 0, 0, 0, 0, 0, 0}, {0, 1, 2, 0, 0, 0, 0, 0},
    {3, 0, 0, 0, 0, 0, 0, 0}, {0, 3, 0, 0, 0, 0, 0, 0}, {1, 3, 0, 0, 0, 0, 0, 0}, {0, 1, 3, 0, 0, 0, 0, 0},
    {2, 3, 0, 0, 0, 0, 0, 0}, {0, 2, 3, 0, 0, 0, 0, 0}, {1, 2, 3, 0, 0, 0, 0, 0}, {0, 1, 2, 3, 0, 0, 0, 0},
};
alignas(16) constexpr int32_t kLaneLimit[4] = {0, 1, 2, 3};

inline __m256d compress_pd(__m256d v, __m256i perm) {
  return _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(v), perm));
}

// base[idx[0..3]] by four scalar loads. Zen 2/3 run a vgatherdpd at ~one lane per 2-3 cycles; these loads and
// two shuffles issue in about 3 (the same values, so the same bits).
inline __m256d load4(const double* base, const uint32_t* idx) {
  const __m128d lo = _mm_loadh_pd(_mm_load_sd(base + idx[0]), base + idx[1]);
  const __m128d hi = _mm_loadh_pd(_mm_load_sd(base + idx[2]), base + idx[3]);
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1);
}

// The springs of the candidates k..k+3 that are valid but do not touch: zeroed (a parted contact forgets its
// shear), by the outer entry over an inner list (zero_springs), else by a masked store.
[[gnu::always_inline]] inline void forget_parted(const PairInputs& in, uint32_t k, __m256d touch_v, __m128i valid) {
  const __m256i parted = _mm256_andnot_si256(_mm256_castpd_si256(touch_v), _mm256_cvtepi32_epi64(valid));
  if (in.entry) {
    zero_springs(in, k, static_cast<uint32_t>(_mm256_movemask_pd(_mm256_castsi256_pd(parted))));
  } else {
    _mm256_maskstore_pd(in.shear_x + k, parted, _mm256_setzero_pd());
    _mm256_maskstore_pd(in.shear_y + k, parted, _mm256_setzero_pd());
  }
}

// kCarryRadii: also store r_i and r_j of each contact (the fast tier's force pass reads them there).
// kHistory: also zero the shear displacement of each candidate that does not touch (as compact.cpp's pass), at its
// list entry: k, or in.entry[k] over the pruned inner list (pair_pipeline.hpp's zero_springs).
template <bool kCarryRadii, bool kHistory = false>
uint32_t find_contacts(const PairInputs& in, uint32_t k0, uint32_t k1, ContactBlock& b) {
  // locals, so the stores below cannot be taken to alias the inputs
  const double *x = in.x, *y = in.y, *r = in.radius;
  const uint32_t *pi = in.pair_i, *pj = in.pair_j;
  uint32_t *ci = b.ci, *cj = b.cj, *ck = b.ck;
  double *bdx = b.dx, *bdy = b.dy, *brsq = b.rsq;
  uint32_t nc = 0;
  const __m128i lane = _mm_load_si128(reinterpret_cast<const __m128i*>(kLaneLimit));
  for (uint32_t k = k0; k < k1; k += 4) {
    __m128i valid, vi, vj;
    __m256d xi, xj, yi, yj, ri, rj;
    if (k + 4 <= k1) {
      valid = _mm_set1_epi32(-1);
      vi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pi + k));
      vj = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pj + k));
      xi = load4(x, pi + k), xj = load4(x, pj + k);
      yi = load4(y, pi + k), yj = load4(y, pj + k);
      ri = load4(r, pi + k), rj = load4(r, pj + k);
    } else {  // the block's last 1-3 candidates: masked-off lanes gather grain 0, harmlessly, masked below
      valid = _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(k1 - k)), lane);
      vi = _mm_maskload_epi32(reinterpret_cast<const int*>(pi + k), valid);
      vj = _mm_maskload_epi32(reinterpret_cast<const int*>(pj + k), valid);
      xi = _mm256_i32gather_pd(x, vi, 8), xj = _mm256_i32gather_pd(x, vj, 8);
      yi = _mm256_i32gather_pd(y, vi, 8), yj = _mm256_i32gather_pd(y, vj, 8);
      ri = _mm256_i32gather_pd(r, vi, 8), rj = _mm256_i32gather_pd(r, vj, 8);
    }
    const __m256d dx = _mm256_sub_pd(xi, xj), dy = _mm256_sub_pd(yi, yj);
    const __m256d rsum = _mm256_add_pd(ri, rj);
    const __m256d rsq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d touch_v = _mm256_and_pd(_mm256_cmp_pd(rsq, _mm256_mul_pd(rsum, rsum), _CMP_LT_OQ),
                                          _mm256_castsi256_pd(_mm256_cvtepi32_epi64(valid)));
    const int touch = _mm256_movemask_pd(touch_v);
    const __m256i perm_pd = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompressPd[touch]));
    const __m256i perm_ix = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompressEpi32[touch]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(ci + nc),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(vi), perm_ix)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cj + nc),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(vj), perm_ix)));
    __m128i vk = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), lane);  // list entries k..k+3
    if constexpr (kHistory)
      if (in.entry) vk = _mm_maskload_epi32(reinterpret_cast<const int*>(in.entry + k), valid);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(ck + nc),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(vk), perm_ix)));
    _mm256_storeu_pd(bdx + nc, compress_pd(dx, perm_pd));
    _mm256_storeu_pd(bdy + nc, compress_pd(dy, perm_pd));
    _mm256_storeu_pd(brsq + nc, compress_pd(rsq, perm_pd));
    if constexpr (kCarryRadii) {
      _mm256_storeu_pd(b.ri + nc, compress_pd(ri, perm_pd));
      _mm256_storeu_pd(b.rj + nc, compress_pd(rj, perm_pd));
    }
    if constexpr (kHistory) forget_parted(in, k, touch_v, valid);
    nc += static_cast<uint32_t>(__builtin_popcount(static_cast<unsigned>(touch)));
  }
  return nc;
}

// The wide operations simd_force_pass.hpp and fast_force_pass.hpp are written over: 4 doubles, masks as all-ones lanes.
struct Wide {
  using V = __m256d;
  using M = __m256d;
  static constexpr uint32_t kLanes = 4;
  static V load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, V v) { _mm256_storeu_pd(p, v); }
  static V set1(double a) { return _mm256_set1_pd(a); }
  static V gather(const double* base, const uint32_t* idx) { return load4(base, idx); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V div(V a, V b) { return _mm256_div_pd(a, b); }
  static V sqrt(V a) { return _mm256_sqrt_pd(a); }
  static V neg(V a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
  static V abs(V a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
  static M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static V select(M m, V a, V b) { return _mm256_blendv_pd(b, a, m); }
  static V div_or_zero(M m, V a, V b) { return _mm256_and_pd(m, _mm256_div_pd(a, b)); }
  // fast tier only
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
  static V fnmadd(V a, V b, V c) { return _mm256_fnmadd_pd(a, b, c); }
  static V min(V a, V b) { return _mm256_min_pd(a, b); }
  static M and_(M a, M b) { return _mm256_and_pd(a, b); }
  static M all_lanes() { return _mm256_castsi256_pd(_mm256_set1_epi64x(-1)); }
  static bool all_of(M counted, M m) { return _mm256_movemask_pd(_mm256_andnot_pd(m, counted)) == 0; }
  static V gather_rows(const double* base, const uint32_t* idx, uint32_t /*n*/) { return load4(base, idx); }
};

}  // namespace

// The viscous law only (KernelInfo::laws): no state.
void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState /*state*/,
             std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_pair_pipeline(p, nl, cp, log, threads, scratch,
                    PairStages{&find_contacts<false>, &simd_contact_forces<Wide>, /*pair_damping=*/true});
}

void compute_fast(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState /*state*/,
                  std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_pair_pipeline(p, nl, cp, log, threads, scratch,
                    PairStages{&find_contacts<true>, &fast_contact_forces<Wide>, /*pair_damping=*/true,
                               /*carry_radii=*/true});
}

// The spring law (contact.k_t > 0): the fast passes, the shear displacements by list entry (PairState), over
// the outer list or (`prune`) the pruned inner list, the distance stage then following each candidate's outer entry
// (two passes: the fused one has no spring).
static void run_fast_spring(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
                            std::vector<PairContact>* log, int threads, KernelScratch& scratch, bool prune) {
  const PairShear shear{state.shear_x, state.shear_y, state.dt};
  run_pair_pipeline(p, nl, cp, log, threads, scratch,
                    PairStages{&find_contacts<true, true>, &fast_contact_forces<Wide, true>, /*pair_damping=*/true,
                               /*carry_radii=*/true, prune},
                    &shear);
}

void compute_fast_spring(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
                         std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_fast_spring(p, nl, cp, state, log, threads, scratch, /*prune=*/false);
}

void compute_pruned(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState /*state*/,
                    std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_pair_pipeline(p, nl, cp, log, threads, scratch,
                    PairStages{&find_contacts<true>, &fast_contact_forces<Wide>, /*pair_damping=*/true,
                               /*carry_radii=*/true, /*prune=*/true});
}

void compute_pruned_spring(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
                           std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_fast_spring(p, nl, cp, state, log, threads, scratch, /*prune=*/true);
}

}  // namespace dem::kernels::avx2
