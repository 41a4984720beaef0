// Owns: the signature every grain-grain contact-force kernel implements, and the registry API.
// Not here: neighbour search (src/engine/cell_list.hpp), the force law (src/engine/contact_model.hpp), walls.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/cell_list.hpp"
#include "engine/contact_model.hpp"
#include "engine/particles.hpp"

namespace dem {

// One active grain-grain contact: force on i from j (j gets the opposite). Indices are memory order.
struct PairContact {
  uint32_t i, j;
  double fx, fy;
};

// Memory a kernel keeps between calls (per-thread contact blocks, spill lists, log pieces), owned by the
// caller: the Simulation holds one, a test or benchmark makes its own. Besides capacity (every entry is
// written before it is read), it keeps values derived from the list and the contact law per list entry,
// recomputed whenever either changes: results never depend on it; a copy starts empty.
class KernelScratch {
 public:
  struct Impl;  // defined by the kernels that use it (pair_pipeline.cpp)
  KernelScratch();
  ~KernelScratch();
  KernelScratch(const KernelScratch&);
  KernelScratch& operator=(const KernelScratch&);
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Adds the grain-grain forces and torques of every pair in `nl` with overlap > 0 to p.fx, p.fy, p.torque
// (the caller zeroes them and adds gravity). When `log` is non-null, appends every active contact
// (in an order that is deterministic for a given kernel and thread count). threads: OpenMP threads this call
// may use (its parallel regions say num_threads; nothing reads omp_get_max_threads()).
using ContactKernelFn = void (*)(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                                 std::vector<PairContact>* log, int threads, KernelScratch& scratch);

namespace isa {
constexpr uint32_t kAvx2Fma = 1u << 0;
constexpr uint32_t kAvx512 = 1u << 1;  // F + DQ + VL
}  // namespace isa

// reference: bitwise the scalar kernel at one thread (the oracle and the tier the byte-identity tests run on);
// fast: the same model in another operation order, held to a stated tolerance of the scalar kernel
// (tests/kernels/test_fast_tier.cpp) and to the same flow (bench/compare_tiers.sh); deterministic per thread count.
enum class KernelTier { kReference, kFast };

struct KernelInfo {
  std::string_view name;         // "avx2"; also the value of --kernel and DEM_KERNEL
  std::string_view description;  // "AVX2+FMA, 4 doubles per register"
  uint32_t required_isa;         // isa:: bitmask; 0 = runs anywhere
  ContactKernelFn fn;
  KernelTier tier = KernelTier::kReference;
};

uint32_t cpu_isa();                              // isa:: bits this CPU (and OS) supports
bool kernel_supported(const KernelInfo& k);
std::span<const KernelInfo> available_kernels();  // every kernel, best first
// "" or "auto": the DEM_KERNEL environment variable if set, else the first supported kernel.
// Throws std::invalid_argument naming the kernel when it is unknown or unsupported here.
const KernelInfo& select_kernel(std::string_view requested);

}  // namespace dem
