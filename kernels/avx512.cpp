// Owns: the AVX-512 stages of the two-pass pipeline (8 doubles per register): gather + compress distance pass,
// full-lane force pass. Not here: blocks, threads, accumulation, the log (pair_pipeline.cpp): no STL in this file.
//
// Changes relative to the reference (scalar.cpp), same arithmetic otherwise:
//  - candidates streamed 8 at a time across grains; touching ones compacted with vcompress (no branches)
//  - the force law of contact_model.hpp restated in intrinsics, in the same operation order, with FMA
//    contraction off: each contact's force is bitwise the reference's (the equivalence test holds it to that)
//  - eta_n = normal_damping(m_eff) read per list entry (the pipeline keeps it from one list build to the
//    next) instead of two mass gathers, a division and a square root per contact
// Names: rsq = |x_i - x_j|^2, rsum = r_i + r_j, m_eff = m_i m_j / (m_i + m_j), w_sum = w_i r_i + w_j r_j.
#pragma GCC optimize("fp-contract=off")
// GCC 12 flags the gathers' unused source operand (an intrinsics-header false positive)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#if defined(SILODEM_AVX512_EMULATED)  // tests/support/emulated_kernels.cpp: this source over SIMDe, on any CPU
#define SILODEM_AVX512_NS avx512_emulated
#else
#include <immintrin.h>
#define SILODEM_AVX512_NS avx512
#endif

#include "kernels/pair_pipeline.hpp"

namespace dem::kernels::SILODEM_AVX512_NS {
namespace {

// x_i, y_i, r_i of 8 candidates. Their rows i are sorted and ~3 candidates share a row, so the 8 rows usually
// lie within 16 consecutive grains: two contiguous loads and a permute replace a gather (which costs ~1 load
// per lane). Near the end of the arrays, or for a sparse stretch, it falls back to the gather.
inline void load_i_side(const double* x, const double* y, const double* r, uint32_t n, const uint32_t* pi,
                        uint32_t k, uint32_t left, __m256i vi, __m512d& xi, __m512d& yi, __m512d& ri) {
  const uint32_t i0 = pi[k], i_last = pi[k + (left >= 8 ? 7 : left - 1)];
  if (i_last - i0 < 16 && i0 + 16 <= n) {
    const __m512i idx = _mm512_cvtepu32_epi64(_mm256_sub_epi32(vi, _mm256_set1_epi32(static_cast<int>(i0))));
    xi = _mm512_permutex2var_pd(_mm512_loadu_pd(x + i0), idx, _mm512_loadu_pd(x + i0 + 8));
    yi = _mm512_permutex2var_pd(_mm512_loadu_pd(y + i0), idx, _mm512_loadu_pd(y + i0 + 8));
    ri = _mm512_permutex2var_pd(_mm512_loadu_pd(r + i0), idx, _mm512_loadu_pd(r + i0 + 8));
  } else {
    xi = _mm512_i32gather_pd(vi, x, 8);
    yi = _mm512_i32gather_pd(vi, y, 8);
    ri = _mm512_i32gather_pd(vi, r, 8);
  }
}

uint32_t find_contacts(const PairInputs& in, uint32_t k0, uint32_t k1, ContactBlock& b) {
  // locals, so the stores below cannot be taken to alias the inputs
  const double *x = in.x, *y = in.y, *r = in.radius;
  const uint32_t *pi = in.pair_i, *pj = in.pair_j;
  const uint32_t n = in.n;
  uint32_t *ci = b.ci, *cj = b.cj, *ck = b.ck;
  double *bdx = b.dx, *bdy = b.dy, *brsq = b.rsq;
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  uint32_t nc = 0;
  for (uint32_t k = k0; k < k1; k += 8) {
    const uint32_t left = k1 - k;
    const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    // masked-off lanes load index 0: the gathers read grain 0, harmlessly, and the lanes are masked below
    const __m256i vi = _mm256_maskz_loadu_epi32(valid, pi + k);
    const __m256i vj = _mm256_maskz_loadu_epi32(valid, pj + k);
    __m512d xi, yi, ri;
    load_i_side(x, y, r, n, pi, k, left, left >= 8 ? vi : _mm256_mask_blend_epi32(valid, _mm256_set1_epi32(static_cast<int>(pi[k])), vi), xi, yi, ri);
    const __m512d xj = _mm512_i32gather_pd(vj, x, 8);
    const __m512d yj = _mm512_i32gather_pd(vj, y, 8);
    const __m512d rj = _mm512_i32gather_pd(vj, r, 8);
    const __m512d dx = _mm512_sub_pd(xi, xj), dy = _mm512_sub_pd(yi, yj);
    const __m512d rsum = _mm512_add_pd(ri, rj);
    const __m512d rsq = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __mmask8 touch = _mm512_mask_cmp_pd_mask(valid, rsq, _mm512_mul_pd(rsum, rsum), _CMP_LT_OQ);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(ci + nc), _mm256_maskz_compress_epi32(touch, vi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(cj + nc), _mm256_maskz_compress_epi32(touch, vj));
    const __m256i vk = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);  // list entries k..k+7
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(ck + nc), _mm256_maskz_compress_epi32(touch, vk));
    _mm512_storeu_pd(bdx + nc, _mm512_maskz_compress_pd(touch, dx));
    _mm512_storeu_pd(bdy + nc, _mm512_maskz_compress_pd(touch, dy));
    _mm512_storeu_pd(brsq + nc, _mm512_maskz_compress_pd(touch, rsq));
    nc += static_cast<uint32_t>(__builtin_popcount(touch));
  }
  return nc;
}

void contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  const __m512d k_n = _mm512_set1_pd(cp.k_n);
  const __m512d mu = _mm512_set1_pd(cp.mu_p);
  const __m512d eta_t_ratio = _mm512_set1_pd(cp.eta_t_ratio);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d sign = _mm512_set1_pd(-0.0);
  // First the normals, in place (rsq -> dist, dx -> n_x, dy -> n_y), as avx2.cpp does: the force law below then
  // has one square root and two divisions on its critical path instead of two and four.
  for (uint32_t c = 0; c < nc; c += 8) {
    const __m512d dist = _mm512_sqrt_pd(_mm512_loadu_pd(b.rsq + c));
    _mm512_storeu_pd(b.dx + c, _mm512_div_pd(_mm512_loadu_pd(b.dx + c), dist));
    _mm512_storeu_pd(b.dy + c, _mm512_div_pd(_mm512_loadu_pd(b.dy + c), dist));
    _mm512_storeu_pd(b.rsq + c, dist);
  }
  for (uint32_t c = 0; c < nc; c += 8) {
    const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.ci + c));
    const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.cj + c));
    const __m512d ri = _mm512_i32gather_pd(vi, in.radius, 8), rj = _mm512_i32gather_pd(vj, in.radius, 8);
    const __m512d wi = _mm512_i32gather_pd(vi, in.omega, 8), wj = _mm512_i32gather_pd(vj, in.omega, 8);
    const __m512d vrx = _mm512_sub_pd(_mm512_i32gather_pd(vi, in.vx, 8), _mm512_i32gather_pd(vj, in.vx, 8));
    const __m512d vry = _mm512_sub_pd(_mm512_i32gather_pd(vi, in.vy, 8), _mm512_i32gather_pd(vj, in.vy, 8));
    const __m512d dist = _mm512_loadu_pd(b.rsq + c);
    const __m512d nx = _mm512_loadu_pd(b.dx + c), ny = _mm512_loadu_pd(b.dy + c);
    const __m512d delta = _mm512_sub_pd(_mm512_add_pd(ri, rj), dist);
    const __m512d w_sum = _mm512_add_pd(_mm512_mul_pd(wi, ri), _mm512_mul_pd(wj, rj));
    // contact_force(): contact-point relative velocity, normal and tangential parts
    const __m512d ux = _mm512_add_pd(vrx, _mm512_mul_pd(w_sum, ny));
    const __m512d uy = _mm512_sub_pd(vry, _mm512_mul_pd(w_sum, nx));
    const __m512d vn = _mm512_add_pd(_mm512_mul_pd(ux, nx), _mm512_mul_pd(uy, ny));
    // normal_damping() of the pair, kept per list entry by the pipeline (bitwise the reference's value)
    const __m512d eta_n =
        _mm512_i32gather_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.ck + c)), in.eta_n, 8);
    __m512d f_n = _mm512_sub_pd(_mm512_mul_pd(k_n, delta), _mm512_mul_pd(eta_n, vn));
    if (cp.clip_normal) f_n = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(f_n, zero, _CMP_LT_OQ), f_n, zero);
    const __m512d vtx = _mm512_sub_pd(ux, _mm512_mul_pd(vn, nx));
    const __m512d vty = _mm512_sub_pd(uy, _mm512_mul_pd(vn, ny));
    const __m512d vt = _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(vtx, vtx), _mm512_mul_pd(vty, vty)));
    const __m512d cap = _mm512_mul_pd(mu, _mm512_andnot_pd(sign, f_n));
    const __m512d visc = _mm512_mul_pd(_mm512_mul_pd(eta_t_ratio, eta_n), vt);
    // std::min(visc, cap) = cap < visc ? cap : visc
    const __m512d ft = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(cap, visc, _CMP_LT_OQ), visc, cap);
    const __mmask8 slip = _mm512_cmp_pd_mask(vt, zero, _CMP_GT_OQ);  // F_t = 0 when v_t = 0
    const __m512d neg_ft = _mm512_xor_pd(ft, sign);
    const __m512d ftx = _mm512_maskz_div_pd(slip, _mm512_mul_pd(neg_ft, vtx), vt);
    const __m512d fty = _mm512_maskz_div_pd(slip, _mm512_mul_pd(neg_ft, vty), vt);
    const __m512d t_cross = _mm512_sub_pd(_mm512_mul_pd(nx, fty), _mm512_mul_pd(ny, ftx));
    _mm512_storeu_pd(b.fx + c, _mm512_add_pd(_mm512_mul_pd(f_n, nx), ftx));
    _mm512_storeu_pd(b.fy + c, _mm512_add_pd(_mm512_mul_pd(f_n, ny), fty));
    _mm512_storeu_pd(b.ti + c, _mm512_mul_pd(_mm512_xor_pd(ri, sign), t_cross));
    _mm512_storeu_pd(b.tj + c, _mm512_mul_pd(_mm512_xor_pd(rj, sign), t_cross));
  }
}

}  // namespace

void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, std::vector<PairContact>* log,
             int threads, KernelScratch& scratch) {
  run_pair_pipeline(p, nl, cp, log, threads, scratch, PairStages{&find_contacts, &contact_forces, /*pair_damping=*/true});
}

}  // namespace dem::kernels::SILODEM_AVX512_NS
