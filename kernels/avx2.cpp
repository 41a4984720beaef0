// Owns: the AVX2 stages of the two-pass pipeline (4 doubles per register): distance pass compacted
// through a permutation table, full-lane force pass. Not here: blocks, threads, accumulation, the log
// (pair_pipeline.cpp): no STL in this file.
//
// Changes relative to the reference (scalar.cpp), same arithmetic otherwise:
//  - candidates streamed 4 at a time across grains, their grains read by four scalar loads per vector (load4:
//    cheaper than vgatherdpd on AMD Zen); touching ones compacted by a 16-entry permutation
//    table (AVX2 has no compress instruction), stored with full-width stores
//  - the force law of contact_model.hpp restated in intrinsics, in the same operation order, with FMA
//    contraction off: each contact's force is bitwise the reference's (the equivalence test holds it to that)
//  - eta_n = normal_damping(m_eff) read per list entry (the pipeline keeps it from one list build to the
//    next) instead of two mass gathers, a division and a square root per contact
// Names: rsq = |x_i - x_j|^2, rsum = r_i + r_j, m_eff = m_i m_j / (m_i + m_j), w_sum = w_i r_i + w_j r_j.
#pragma GCC optimize("fp-contract=off")
// GCC 12 flags the gathers' unused source operand (an intrinsics-header false positive)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include "kernels/pair_pipeline.hpp"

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
    const __m128i vk = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(k)), lane);  // list entries k..k+3
    _mm_storeu_si128(reinterpret_cast<__m128i*>(ck + nc),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castsi128_si256(vk), perm_ix)));
    _mm256_storeu_pd(bdx + nc, compress_pd(dx, perm_pd));
    _mm256_storeu_pd(bdy + nc, compress_pd(dy, perm_pd));
    _mm256_storeu_pd(brsq + nc, compress_pd(rsq, perm_pd));
    nc += static_cast<uint32_t>(__builtin_popcount(static_cast<unsigned>(touch)));
  }
  return nc;
}

void contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  const __m256d k_n = _mm256_set1_pd(cp.k_n);
  const __m256d mu = _mm256_set1_pd(cp.mu_p);
  const __m256d eta_t_ratio = _mm256_set1_pd(cp.eta_t_ratio);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0);
  // First the normals, in place (rsq -> dist, dx -> n_x, dy -> n_y): a square root and two divisions per vector
  // with nothing else in their way, so the divider overlaps them across iterations; the force law below then
  // has one square root and two divisions on its critical path instead of two and four.
  for (uint32_t c = 0; c < nc; c += 4) {
    const __m256d dist = _mm256_sqrt_pd(_mm256_loadu_pd(b.rsq + c));
    _mm256_storeu_pd(b.dx + c, _mm256_div_pd(_mm256_loadu_pd(b.dx + c), dist));
    _mm256_storeu_pd(b.dy + c, _mm256_div_pd(_mm256_loadu_pd(b.dy + c), dist));
    _mm256_storeu_pd(b.rsq + c, dist);
  }
  for (uint32_t c = 0; c < nc; c += 4) {
    // entries up to nc rounded to kLanePad hold padding contacts: always four lanes
    const uint32_t *vi = b.ci + c, *vj = b.cj + c;
    const __m256d ri = load4(in.radius, vi), rj = load4(in.radius, vj);
    const __m256d wi = load4(in.omega, vi), wj = load4(in.omega, vj);
    const __m256d vrx = _mm256_sub_pd(load4(in.vx, vi), load4(in.vx, vj));
    const __m256d vry = _mm256_sub_pd(load4(in.vy, vi), load4(in.vy, vj));
    const __m256d dist = _mm256_loadu_pd(b.rsq + c);
    const __m256d nx = _mm256_loadu_pd(b.dx + c), ny = _mm256_loadu_pd(b.dy + c);
    const __m256d delta = _mm256_sub_pd(_mm256_add_pd(ri, rj), dist);
    const __m256d w_sum = _mm256_add_pd(_mm256_mul_pd(wi, ri), _mm256_mul_pd(wj, rj));
    // contact_force(): contact-point relative velocity, normal and tangential parts
    const __m256d ux = _mm256_add_pd(vrx, _mm256_mul_pd(w_sum, ny));
    const __m256d uy = _mm256_sub_pd(vry, _mm256_mul_pd(w_sum, nx));
    const __m256d vn = _mm256_add_pd(_mm256_mul_pd(ux, nx), _mm256_mul_pd(uy, ny));
    // normal_damping() of the pair, kept per list entry by the pipeline (bitwise the reference's value)
    const __m256d eta_n = load4(in.eta_n, b.ck + c);
    __m256d f_n = _mm256_sub_pd(_mm256_mul_pd(k_n, delta), _mm256_mul_pd(eta_n, vn));
    if (cp.clip_normal) f_n = _mm256_blendv_pd(f_n, zero, _mm256_cmp_pd(f_n, zero, _CMP_LT_OQ));
    const __m256d vtx = _mm256_sub_pd(ux, _mm256_mul_pd(vn, nx));
    const __m256d vty = _mm256_sub_pd(uy, _mm256_mul_pd(vn, ny));
    const __m256d vt = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(vtx, vtx), _mm256_mul_pd(vty, vty)));
    const __m256d cap = _mm256_mul_pd(mu, _mm256_andnot_pd(sign, f_n));
    const __m256d visc = _mm256_mul_pd(_mm256_mul_pd(eta_t_ratio, eta_n), vt);
    // std::min(visc, cap) = cap < visc ? cap : visc
    const __m256d ft = _mm256_blendv_pd(visc, cap, _mm256_cmp_pd(cap, visc, _CMP_LT_OQ));
    const __m256d slip = _mm256_cmp_pd(vt, zero, _CMP_GT_OQ);  // F_t = 0 when v_t = 0
    const __m256d neg_ft = _mm256_xor_pd(ft, sign);
    const __m256d ftx = _mm256_and_pd(slip, _mm256_div_pd(_mm256_mul_pd(neg_ft, vtx), vt));
    const __m256d fty = _mm256_and_pd(slip, _mm256_div_pd(_mm256_mul_pd(neg_ft, vty), vt));
    const __m256d t_cross = _mm256_sub_pd(_mm256_mul_pd(nx, fty), _mm256_mul_pd(ny, ftx));
    _mm256_storeu_pd(b.fx + c, _mm256_add_pd(_mm256_mul_pd(f_n, nx), ftx));
    _mm256_storeu_pd(b.fy + c, _mm256_add_pd(_mm256_mul_pd(f_n, ny), fty));
    _mm256_storeu_pd(b.ti + c, _mm256_mul_pd(_mm256_xor_pd(ri, sign), t_cross));
    _mm256_storeu_pd(b.tj + c, _mm256_mul_pd(_mm256_xor_pd(rj, sign), t_cross));
  }
}

}  // namespace

void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, std::vector<PairContact>* log,
             int threads, KernelScratch& scratch) {
  run_pair_pipeline(p, nl, cp, log, threads, scratch, PairStages{&find_contacts, &contact_forces, /*pair_damping=*/true});
}

}  // namespace dem::kernels::avx2
