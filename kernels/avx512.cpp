// Owns: the AVX-512 stages of the two-pass pipeline (8 doubles per register): gather + compress distance pass,
// full-lane force pass. Not here: blocks, threads, accumulation, the log (pair_pipeline.cpp): no STL in this file.
//
// Changes relative to the reference (scalar.cpp), same arithmetic otherwise:
//  - candidates streamed 8 at a time across grains; touching ones compacted with vcompress (no branches)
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
#if defined(SILODEM_AVX512_EMULATED)  // tests/support/emulated_kernels.cpp: this source over SIMDe, on any CPU
#define SILODEM_AVX512_NS avx512_emulated
#else
#include <immintrin.h>
#define SILODEM_AVX512_NS avx512
#endif

#include "kernels/fast_force_pass.hpp"
#include "kernels/pair_pipeline.hpp"
#include "kernels/simd_force_pass.hpp"

namespace dem::kernels::SILODEM_AVX512_NS {
namespace {

// x_i, y_i, r_i of 8 candidates. Their rows i are sorted and ~3 candidates share a row, so the 8 rows usually
// lie within 16 consecutive grains: two contiguous loads and a permute replace a gather (which costs ~1 load
// per lane). Near the end of the arrays, or for a sparse stretch, it falls back to the gather.
// Where the i-side of 8 candidates is read from: a 16-grain window at i0 (idx: each lane's offset in it), or, when
// the rows do not fit one, a gather at vi.
struct RowWindow {
  bool window;
  uint32_t i0;
  __m512i idx;
  __m256i vi;
  RowWindow(const uint32_t* pi, uint32_t k, uint32_t left, uint32_t n, __m256i rows) : i0(pi[k]), vi(rows) {
    const uint32_t i_last = pi[k + (left >= 8 ? 7 : left - 1)];
    window = i_last - i0 < 16 && i0 + 16 <= n;
    idx = _mm512_cvtepu32_epi64(_mm256_sub_epi32(vi, _mm256_set1_epi32(static_cast<int>(i0))));
  }
  __m512d read(const double* base) const {
    return window ? _mm512_permutex2var_pd(_mm512_loadu_pd(base + i0), idx, _mm512_loadu_pd(base + i0 + 8))
                  : _mm512_i32gather_pd(vi, base, 8);
  }
};

inline void load_i_side(const double* x, const double* y, const double* r, uint32_t n, const uint32_t* pi,
                        uint32_t k, uint32_t left, __m256i vi, __m512d& xi, __m512d& yi, __m512d& ri) {
  const RowWindow w(pi, k, left, n, vi);
  xi = w.read(x);
  yi = w.read(y);
  ri = w.read(r);
}

// kCarryRadii: also store r_i and r_j of each contact (the fast tier's force pass reads them there).
// kHistory: also zero the shear displacement of each candidate that does not touch (as compact.cpp's pass), at its
// list entry: k, or in.entry[k] over the pruned inner list (pair_pipeline.hpp's zero_springs).
template <bool kCarryRadii, bool kHistory = false>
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
    __m256i vk = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);  // list entries k..k+7
    if constexpr (kHistory)
      if (in.entry) vk = _mm256_maskz_loadu_epi32(valid, in.entry + k);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(ck + nc), _mm256_maskz_compress_epi32(touch, vk));
    _mm512_storeu_pd(bdx + nc, _mm512_maskz_compress_pd(touch, dx));
    _mm512_storeu_pd(bdy + nc, _mm512_maskz_compress_pd(touch, dy));
    _mm512_storeu_pd(brsq + nc, _mm512_maskz_compress_pd(touch, rsq));
    if constexpr (kCarryRadii) {
      _mm512_storeu_pd(b.ri + nc, _mm512_maskz_compress_pd(touch, ri));
      _mm512_storeu_pd(b.rj + nc, _mm512_maskz_compress_pd(touch, rj));
    }
    if constexpr (kHistory) {
      const __mmask8 parted = static_cast<__mmask8>(valid & ~touch);
      if (in.entry) {
        zero_springs(in, k, parted);
      } else {
        _mm512_mask_storeu_pd(in.shear_x + k, parted, _mm512_setzero_pd());
        _mm512_mask_storeu_pd(in.shear_y + k, parted, _mm512_setzero_pd());
      }
    }
    nc += static_cast<uint32_t>(__builtin_popcount(touch));
  }
  return nc;
}

// The wide operations simd_force_pass.hpp and fast_force_pass.hpp are written over: 8 doubles, AVX-512 lane masks.
struct Wide {
  using V = __m512d;
  using M = __mmask8;
  static constexpr uint32_t kLanes = 8;
  static V load(const double* p) { return _mm512_loadu_pd(p); }
  static void store(double* p, V v) { _mm512_storeu_pd(p, v); }
  static V set1(double a) { return _mm512_set1_pd(a); }
  static V gather(const double* base, const uint32_t* idx) {
    return _mm512_i32gather_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx)), base, 8);
  }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V sqrt(V a) { return _mm512_sqrt_pd(a); }
  static V neg(V a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
  static V abs(V a) { return _mm512_andnot_pd(_mm512_set1_pd(-0.0), a); }
  static M lt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M gt(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static V select(M m, V a, V b) { return _mm512_mask_blend_pd(m, b, a); }
  static V div_or_zero(M m, V a, V b) { return _mm512_maskz_div_pd(m, a, b); }
  // fast tier only
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_pd(a, b, c); }
  static V fnmadd(V a, V b, V c) { return _mm512_fnmadd_pd(a, b, c); }
  static V min(V a, V b) { return _mm512_min_pd(a, b); }
  static M and_(M a, M b) { return static_cast<M>(a & b); }
  static M all_lanes() { return static_cast<M>(0xFF); }
  static bool all_of(M counted, M m) { return (counted & ~m & 0xFF) == 0; }
  // base[idx[0..7]] for ascending idx: within a 16-grain window (the usual case: a row has ~1.5 contacts) two
  // contiguous loads and a permute, as the distance pass reads its i-side; else a gather. The same values.
  static V gather_rows(const double* base, const uint32_t* idx, uint32_t n) {
    return RowWindow(idx, 0, 8, n, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx))).read(base);
  }
};

// eta[k..k+7], the lanes past the block's end read eta[k] (nothing past the array's end is read)
inline __m512d eta_by_entry(const double* eta, uint32_t k, uint32_t left, __mmask8 valid) {
  if (left >= 8) return _mm512_loadu_pd(eta + k);
  const __m256i entries =
      _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  return _mm512_i32gather_pd(_mm256_mask_blend_epi32(valid, _mm256_set1_epi32(static_cast<int>(k)), entries), eta, 8);
}

// The fused stage (PairStages::find_and_force) of the fast tier over the pruned inner list, where ~3 in 4 lanes
// touch: each vector of 8 candidates gets the distance test and, if any lane touches, fast_force_pass.hpp's force
// in registers, its touching lanes compressed straight to the block's results (no contact written and read back).
// The same loads, tests and law as find_contacts + fast_contact_forces lane by lane: bitwise the same forces.
uint32_t find_and_force(const PairInputs& in, const ForceInputs& fin, const ContactParams& cp, uint32_t k0,
                        uint32_t k1, ContactBlock& b) {
  const double *x = in.x, *y = in.y, *r = in.radius;
  const uint32_t *pi = in.pair_i, *pj = in.pair_j;
  const uint32_t n = in.n;
  const FastForceConstants<Wide> kc(cp);
  uint32_t nc = 0;
  for (uint32_t k = k0; k < k1; k += 8) {
    const uint32_t left = k1 - k;
    const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    // masked-off lanes load index 0 (their i: the first row's): harmless reads, masked below
    const __m256i vi = _mm256_maskz_loadu_epi32(valid, pi + k);
    const __m256i vj = _mm256_maskz_loadu_epi32(valid, pj + k);
    const RowWindow w(pi, k, left, n,
                      left >= 8 ? vi : _mm256_mask_blend_epi32(valid, _mm256_set1_epi32(static_cast<int>(pi[k])), vi));
    const __m512d ri = w.read(r), rj = _mm512_i32gather_pd(vj, r, 8);
    const __m512d dx = _mm512_sub_pd(w.read(x), _mm512_i32gather_pd(vj, x, 8));
    const __m512d dy = _mm512_sub_pd(w.read(y), _mm512_i32gather_pd(vj, y, 8));
    const __m512d rsum = _mm512_add_pd(ri, rj);
    const __m512d rsq = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __mmask8 touch = _mm512_mask_cmp_pd_mask(valid, rsq, _mm512_mul_pd(rsum, rsum), _CMP_LT_OQ);
    if (touch == 0) continue;
    const __m512d vrx = _mm512_sub_pd(w.read(fin.vx), _mm512_i32gather_pd(vj, fin.vx, 8));
    const __m512d vry = _mm512_sub_pd(w.read(fin.vy), _mm512_i32gather_pd(vj, fin.vy, 8));
    const FastForce<Wide> f = fast_force<Wide>(kc, cp.clip_normal, ri, rj, w.read(fin.omega),
                                               _mm512_i32gather_pd(vj, fin.omega, 8), vrx, vry, rsq, dx, dy,
                                               eta_by_entry(fin.eta_n, k, left, valid), touch);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.ci + nc), _mm256_maskz_compress_epi32(touch, vi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.cj + nc), _mm256_maskz_compress_epi32(touch, vj));
    _mm512_storeu_pd(b.fx + nc, _mm512_maskz_compress_pd(touch, f.fx));
    _mm512_storeu_pd(b.fy + nc, _mm512_maskz_compress_pd(touch, f.fy));
    _mm512_storeu_pd(b.ti + nc, _mm512_maskz_compress_pd(touch, f.ti));
    _mm512_storeu_pd(b.tj + nc, _mm512_maskz_compress_pd(touch, f.tj));
    nc += static_cast<uint32_t>(__builtin_popcount(touch));
  }
  return nc;
}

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
                               /*carry_radii=*/true, /*prune=*/true, &find_and_force});
}

void compute_pruned_spring(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
                           std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  run_fast_spring(p, nl, cp, state, log, threads, scratch, /*prune=*/true);
}

}  // namespace dem::kernels::SILODEM_AVX512_NS
