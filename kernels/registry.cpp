// Owns: the kernel table (best first), CPU feature detection and the selection rule.
// Not here: kernel code. A new kernel is one file plus one row here (its laws named in .laws).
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
    {.name = "avx512_fast",
     .description = "fast tier, AVX-512: the avx512 pipeline with FMA, one division per normal and per F_t, radii "
                    "carried from the distance pass, row-window loads; OpenMP",
     .required_isa = isa::kAvx512,
     .tier = KernelTier::kFast,
     .laws = {.viscous = &kernels::avx512::compute_fast,
              .spring = &kernels::avx512::compute_fast_spring}},
    {.name = "avx2_fast",
     .description = "fast tier, AVX2: the avx2 pipeline with FMA, one division per normal and per F_t, radii carried "
                    "from the distance pass; OpenMP",
     .required_isa = isa::kAvx2Fma,
     .tier = KernelTier::kFast,
     .laws = {.viscous = &kernels::avx2::compute_fast,
              .spring = &kernels::avx2::compute_fast_spring}},
    {.name = "avx512_pruned",
     .description = "fast tier, AVX-512: avx512_fast's stages over an inner list pruned to a 0.05 d gap every few "
                    "steps, distance and force fused (the spring law: two passes; bitwise avx512_fast); OpenMP",
     .required_isa = isa::kAvx512,
     .tier = KernelTier::kFast,
     .laws = {.viscous = &kernels::avx512::compute_pruned,
              .spring = &kernels::avx512::compute_pruned_spring}},
    {.name = "avx2_pruned",
     .description = "fast tier, AVX2: avx2_fast's stages over an inner list pruned to a 0.05 d gap every few steps "
                    "(bitwise avx2_fast); OpenMP",
     .required_isa = isa::kAvx2Fma,
     .tier = KernelTier::kFast,
     .laws = {.viscous = &kernels::avx2::compute_pruned,
              .spring = &kernels::avx2::compute_pruned_spring}},
    {.name = "avx512",
     .description = "reference tier, AVX-512: 8-wide distance pass + vcompress to dense contacts, 8-wide forces; "
                    "OpenMP",
     .required_isa = isa::kAvx512,
     .laws = {.viscous = &kernels::avx512::compute}},
    {.name = "avx2",
     .description = "reference tier, AVX2: 4-wide distance pass + table compress to dense contacts, 4-wide forces; "
                    "OpenMP",
     .required_isa = isa::kAvx2Fma,
     .laws = {.viscous = &kernels::avx2::compute}},
    {.name = "compact",
     .description = "reference tier, portable: branch-free compaction to dense contacts, scalar forces; OpenMP",
     .laws = {.viscous = &kernels::compact::compute<ContactLaw::kViscous>,
              .spring = &kernels::compact::compute<ContactLaw::kSpring>}},
    {.name = "scalar",
     .description = "reference tier, the oracle: plain loop over the half list, no intrinsics",
     .laws = {.viscous = &kernels::scalar::compute<ContactLaw::kViscous>,
              .spring = &kernels::scalar::compute<ContactLaw::kSpring>,
              .viscous_rolling = &kernels::scalar::compute<ContactLaw::kViscousRolling>,
              .spring_rolling = &kernels::scalar::compute<ContactLaw::kSpringRolling>}},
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

std::string missing_law(const KernelInfo& k, ContactLaw law) {
  const ContactLawNames says = contact_law_names(law);
  std::string with;
  for (const auto& h : kKernels)
    if (h.implements(law)) with += (with.empty() ? "" : ", ") + std::string(h.name);
  return "kernel '" + std::string(k.name) + "' has no " + std::string(says.kernel_part) + ", which " +
         std::string(says.chosen_by) + " needs (kernels with it: " + with + "; or run.kernel = auto)";
}

const KernelInfo& select_kernel(std::string_view requested, ContactLaw law) {
  std::string want(requested);
  if (want.empty() || want == "auto") {
    if (const char* env = std::getenv("DEM_KERNEL"); env && *env) want = env;
  }
  if (want.empty() || want == "auto") {
    for (const auto& k : kKernels)
      if (kernel_supported(k) && k.implements(law)) return k;
  }
  for (const auto& k : kKernels) {
    if (k.name == want) {
      if (!kernel_supported(k)) throw std::invalid_argument("kernel '" + want + "' is not supported on this CPU");
      if (!k.implements(law)) throw std::invalid_argument(missing_law(k, law));
      return k;
    }
  }
  std::string names;
  for (const auto& k : kKernels) names += (names.empty() ? "" : ", ") + std::string(k.name);
  throw std::invalid_argument("unknown kernel '" + want + "' (known: auto, " + names + ")");
}

}  // namespace dem
