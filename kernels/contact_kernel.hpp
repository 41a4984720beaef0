// Owns: the signature every grain-grain contact-force kernel implements (one per contact law), and the registry API.
// Not here: neighbour search (src/engine/cell_list.hpp), the force law (src/engine/contact_model.hpp), walls.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/cell_list.hpp"
#include "engine/contact_law.hpp"
#include "engine/contact_model.hpp"
#include "engine/particles.hpp"

namespace dem {

// One active grain-grain contact: force on i from j (j gets the opposite). Indices are memory order.
struct PairContact {
  uint32_t i, j;
  double fx, fy;
};

namespace kernels {
class PipelineScratch;  // the pair pipeline's memory and per-list cache (defined in pair_pipeline.cpp)
}

// Memory the kernels keep between calls, owned by the caller: the Simulation holds one beside its neighbour
// list, a test or benchmark makes its own. Only the pair pipeline (the compact and SIMD kernels) keeps any:
// per-thread contact blocks, spill lists and log pieces (capacity only: every entry is written before it is
// read), and normal_damping() per list entry with the key it was computed for (the list's entries' address and
// count, its build number, the contact law), recomputed whenever the key changes, so results never depend on it.
// A copy is a real copy (a copied Simulation's scratch holds what the original's did; used with the copy's own
// list, whose entries live elsewhere, its cache no longer matches and is recomputed); so is an assignment.
class KernelScratch {
 public:
  KernelScratch();
  ~KernelScratch();
  KernelScratch(const KernelScratch& other);
  KernelScratch& operator=(const KernelScratch& other);
  kernels::PipelineScratch& pipeline() { return *pipeline_; }

 private:
  std::unique_ptr<kernels::PipelineScratch> pipeline_;  // never null
};

// Adds the grain-grain forces and torques of every pair in `nl` with overlap > 0 to p.fx, p.fy, p.torque
// (the caller zeroes them and adds gravity), by the contact law the entry point is registered for
// (KernelInfo::laws), whose state per list entry is `state` (empty for a law without state; see PairState).
// When `log` is non-null, appends every active contact (in an order that is deterministic for a given kernel
// and thread count). threads: OpenMP threads this call may use (its parallel regions say num_threads; nothing
// reads omp_get_max_threads()).
using ContactKernelFn = void (*)(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
                                 std::vector<PairContact>* log, int threads, KernelScratch& scratch);

// The pair pipeline's view of the spring law's PairState (kernels/pair_pipeline.hpp); an entry point converts.
struct PairShear {
  double *x, *y;
  double dt;  // 0 for a force evaluation that is not a step (the initial forces)
};

namespace isa {
constexpr uint32_t kAvx2Fma = 1u << 0;
constexpr uint32_t kAvx512 = 1u << 1;  // F + DQ + VL
}  // namespace isa

// reference: bitwise the scalar kernel at one thread (the oracle and the tier the byte-identity tests run on);
// fast: the same model in another operation order, held to a stated tolerance of the scalar kernel
// (tests/kernels/test_fast_tier.cpp) and to the same flow (bench/compare_tiers.sh); deterministic per thread count.
enum class KernelTier { kReference, kFast };

// A kernel's entry point for each contact law; null for a law it does not implement. Rows name theirs
// (.laws = {.viscous = &f, .spring = &g}); a new law is a new field and its case below.
struct LawEntries {
  ContactKernelFn viscous = nullptr;  // ContactLaw::kViscous
  ContactKernelFn spring = nullptr;   // ContactLaw::kSpring
  ContactKernelFn viscous_rolling = nullptr;  // ContactLaw::kViscousRolling
  ContactKernelFn spring_rolling = nullptr;   // ContactLaw::kSpringRolling
  constexpr ContactKernelFn operator[](ContactLaw law) const {
    switch (law) {
      case ContactLaw::kViscous: return viscous;
      case ContactLaw::kSpring: return spring;
      case ContactLaw::kViscousRolling: return viscous_rolling;
      case ContactLaw::kSpringRolling: return spring_rolling;
    }
    return nullptr;
  }
};

// One row of the table (registry.cpp), filled by designated initializers.
struct KernelInfo {
  std::string_view name;         // "avx2"; also the value of --kernel and DEM_KERNEL
  std::string_view description;  // "AVX2+FMA, 4 doubles per register"
  uint32_t required_isa = 0;     // isa:: bitmask; 0 = runs anywhere
  KernelTier tier = KernelTier::kReference;
  LawEntries laws;
  ContactKernelFn fn(ContactLaw law) const { return laws[law]; }
  bool implements(ContactLaw law) const { return laws[law] != nullptr; }
  bool contact_history() const { return implements(ContactLaw::kSpring); }  // `silodem kernels`' history column
};

uint32_t cpu_isa();                              // isa:: bits this CPU (and OS) supports
bool kernel_supported(const KernelInfo& k);
std::span<const KernelInfo> available_kernels();  // every kernel, best first
// "" or "auto": the DEM_KERNEL environment variable if set, else the first supported kernel that implements
// `law`. Throws std::invalid_argument naming the kernel when it is unknown or unsupported here, or named but
// without `law` (missing_law's message).
const KernelInfo& select_kernel(std::string_view requested, ContactLaw law = ContactLaw::kViscous);
// "kernel 'avx2' has no contact history, which contact.k_t > 0 needs (kernels with it: compact, scalar; or
// run.kernel = auto)": the refusal of a kernel k without law.
std::string missing_law(const KernelInfo& k, ContactLaw law);

}  // namespace dem
