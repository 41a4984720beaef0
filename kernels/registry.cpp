// Owns: the kernel table (best first), CPU feature detection and the selection rule.
// Not here: kernel code. A new kernel is one file plus one row here.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"

namespace dem {
namespace {

// Best first: the order is the benchmarks' on the CPUs measured (docs/PERFORMANCE.md), not the ISA width's. The
// fast tier leads: auto runs it wherever the CPU can. avx512_fast before avx2_fast: on AMD Zen 5 (the one CPU here
// with both) the kernel benchmark at N = 1e4 ran 1.09x faster with it (quiet, medians of 3); Zen 3 has only
// avx2. The pruned traversal (avx*_pruned, bitwise avx*_fast) follows them: on Zen 5's step benchmark it measured
// within 2 % of avx512_fast (docs/PERFORMANCE.md, 2026-12-24), not enough to lead. A CPU kind measured otherwise
// would get its own order here, keyed on cpu_isa() and the vendor and family, not a run-time race (auto must pick
// the same kernel on every run, or results would change between runs).
constexpr KernelInfo kKernels[] = {
    {"avx512_fast", "fast tier, AVX-512: the avx512 pipeline with FMA, one division per normal and per F_t, radii "
     "carried from the distance pass, row-window loads; OpenMP", isa::kAvx512, &kernels::avx512::compute_fast,
     KernelTier::kFast},
    {"avx2_fast", "fast tier, AVX2: the avx2 pipeline with FMA, one division per normal and per F_t, radii carried "
     "from the distance pass; OpenMP", isa::kAvx2Fma, &kernels::avx2::compute_fast, KernelTier::kFast},
    {"avx512_pruned", "fast tier, AVX-512: avx512_fast's stages over an inner list pruned to a 0.05 d gap every few "
     "steps (bitwise avx512_fast); OpenMP", isa::kAvx512, &kernels::avx512::compute_pruned, KernelTier::kFast},
    {"avx2_pruned", "fast tier, AVX2: avx2_fast's stages over an inner list pruned to a 0.05 d gap every few steps "
     "(bitwise avx2_fast); OpenMP", isa::kAvx2Fma, &kernels::avx2::compute_pruned, KernelTier::kFast},
    {"avx512", "reference tier, AVX-512: 8-wide distance pass + vcompress to dense contacts, 8-wide forces; OpenMP", isa::kAvx512,
     &kernels::avx512::compute},
    {"avx2", "reference tier, AVX2: 4-wide distance pass + table compress to dense contacts, 4-wide forces; OpenMP", isa::kAvx2Fma,
     &kernels::avx2::compute},
    {"compact", "reference tier, portable: branch-free compaction to dense contacts, scalar forces; OpenMP", 0,
     &kernels::compact::compute, KernelTier::kReference, &kernels::compact::compute_history},
    {"scalar", "reference tier, the oracle: plain loop over the half list, no intrinsics", 0, &kernels::scalar::compute,
     KernelTier::kReference, &kernels::scalar::compute_history},
};

}  // namespace

uint32_t cpu_isa() {
  uint32_t bits = 0;
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) bits |= isa::kAvx2Fma;
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
    bits |= isa::kAvx512;
  return bits;
}

bool kernel_supported(const KernelInfo& k) { return (k.required_isa & ~cpu_isa()) == 0; }

std::span<const KernelInfo> available_kernels() { return kKernels; }

const KernelInfo& select_kernel(std::string_view requested, bool contact_history) {
  std::string want(requested);
  if (want.empty() || want == "auto") {
    if (const char* env = std::getenv("DEM_KERNEL"); env && *env) want = env;
  }
  if (want.empty() || want == "auto") {
    for (const auto& k : kKernels)
      if (kernel_supported(k) && (!contact_history || k.contact_history())) return k;
  }
  for (const auto& k : kKernels) {
    if (k.name == want) {
      if (!kernel_supported(k)) throw std::invalid_argument("kernel '" + want + "' is not supported on this CPU");
      if (contact_history && !k.contact_history()) {
        std::string with;
        for (const auto& h : kKernels)
          if (h.contact_history()) with += (with.empty() ? "" : ", ") + std::string(h.name);
        throw std::invalid_argument("kernel '" + want + "' has no contact history, which contact.k_t > 0 needs (kernels "
                                    "with it: " + with + "; or run.kernel = auto)");
      }
      return k;
    }
  }
  std::string names;
  for (const auto& k : kKernels) names += (names.empty() ? "" : ", ") + std::string(k.name);
  throw std::invalid_argument("unknown kernel '" + want + "' (known: auto, " + names + ")");
}

}  // namespace dem
