// Owns: kernels/avx512.cpp compiled again over SIMDe's portable AVX-512 (no ISA flags): test kernels avx512_emulated and
// avx512_fast_emulated; the intrinsics SIMDe 0.7.4 lacks or rounds otherwise (its FMA), written lane by lane.
#include "support/emulated_kernels.hpp"

#if __has_include(<simde/x86/avx512.h>)
#define SIMDE_ENABLE_NATIVE_ALIASES
#include <simde/x86/avx512.h>

#include <cmath>
#include <cstdint>
#include <cstring>

typedef simde__mmask8 __mmask8;  // SIMDe aliases the vector types but not the mask types

namespace dem::test::emulation {

inline simde__m256i maskz_loadu_epi32(simde__mmask8 k, const void* p) {  // masked-off lanes are not read
  int32_t v[8] = {};
  for (int l = 0; l < 8; ++l)
    if (k >> l & 1) std::memcpy(&v[l], static_cast<const char*>(p) + 4 * l, 4);
  return simde_mm256_loadu_si256(v);
}
// fused multiply-adds, one rounding each, as the hardware's (SIMDe's may round the product first)
inline simde__m512d fmadd_pd(simde__m512d a, simde__m512d b, simde__m512d c, double sign) {
  double va[8], vb[8], vc[8];
  simde_mm512_storeu_pd(va, a);
  simde_mm512_storeu_pd(vb, b);
  simde_mm512_storeu_pd(vc, c);
  for (int l = 0; l < 8; ++l) va[l] = std::fma(sign * va[l], vb[l], vc[l]);
  return simde_mm512_loadu_pd(va);
}
inline simde__m512i cvtepu32_epi64(simde__m256i a) {
  uint32_t in[8];
  uint64_t out[8];
  simde_mm256_storeu_si256(in, a);
  for (int l = 0; l < 8; ++l) out[l] = in[l];
  return simde_mm512_loadu_si512(out);
}
inline simde__m512d i32gather_pd(simde__m256i idx, const void* base, int scale) {
  int32_t ix[8];
  double v[8];
  simde_mm256_storeu_si256(ix, idx);
  for (int l = 0; l < 8; ++l) std::memcpy(&v[l], static_cast<const char*>(base) + static_cast<std::ptrdiff_t>(ix[l]) * scale, 8);
  return simde_mm512_loadu_pd(v);
}

inline void mask_storeu_pd(double* p, simde__mmask8 k, simde__m512d a) {  // masked-off lanes are not written
  double v[8];
  simde_mm512_storeu_pd(v, a);
  for (int l = 0; l < 8; ++l)
    if (k >> l & 1) p[l] = v[l];
}

}  // namespace dem::test::emulation

#define _mm256_maskz_loadu_epi32(k, p) dem::test::emulation::maskz_loadu_epi32(k, p)
#define _mm512_fmadd_pd(a, b, c) dem::test::emulation::fmadd_pd(a, b, c, 1.0)
#define _mm512_fnmadd_pd(a, b, c) dem::test::emulation::fmadd_pd(a, b, c, -1.0)
#define _mm512_cvtepu32_epi64(a) dem::test::emulation::cvtepu32_epi64(a)
#define _mm512_mask_storeu_pd(p, k, a) dem::test::emulation::mask_storeu_pd(p, k, a)
#define _mm512_i32gather_pd(idx, base, scale) dem::test::emulation::i32gather_pd(idx, base, scale)
#define _mm512_mask_cmp_pd_mask(k, a, b, p) static_cast<__mmask8>((k) & simde_mm512_cmp_pd_mask(a, b, p))

#define SILODEM_AVX512_EMULATED
#include "kernels/avx512.cpp"

namespace dem::test {
namespace {
constexpr KernelInfo kEmulated[] = {
    {.name = "avx512_emulated",
     .description = "kernels/avx512.cpp over SIMDe's portable AVX-512 (tests only)",
     .laws = {.viscous = &kernels::avx512_emulated::compute}},
    {.name = "avx512_fast_emulated",
     .description = "kernels/avx512.cpp's fast tier over SIMDe's portable AVX-512 (tests only)",
     .tier = KernelTier::kFast,
     .laws = {.viscous = &kernels::avx512_emulated::compute_fast,
              .spring = &kernels::avx512_emulated::compute_fast_spring}},
};
}  // namespace
std::span<const KernelInfo> emulated_kernels() { return kEmulated; }
}  // namespace dem::test

#else
namespace dem::test {
std::span<const KernelInfo> emulated_kernels() { return {}; }
}  // namespace dem::test
#endif
