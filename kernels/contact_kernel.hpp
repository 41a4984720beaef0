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
// (the caller zeroes them and adds gravity). When `log` is non-null, appends every active contact
// (in an order that is deterministic for a given kernel and thread count). threads: OpenMP threads this call
// may use (its parallel regions say num_threads; nothing reads omp_get_max_threads()).
using ContactKernelFn = void (*)(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                                 std::vector<PairContact>* log, int threads, KernelScratch& scratch);

// The shear displacement of each entry of `nl` (ContactHistory::pair_x/pair_y) and the time step it advances by.
struct PairShear {
  double *x, *y;
  double dt;  // 0 for a force evaluation that is not a step (the initial forces)
};
// The same contract with the tangential spring (cp.k_t > 0, contact_force_history): also advances the shear of
// each touching entry in place and zeroes that of each entry whose pair does not touch (its contact opened).
using ContactHistoryKernelFn = void (*)(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp,
                                        PairShear shear, std::vector<PairContact>* log, int threads,
                                        KernelScratch& scratch);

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
  ContactHistoryKernelFn history_fn = nullptr;  // the kernel with contact history (contact.k_t > 0); null: none
  bool contact_history() const { return history_fn != nullptr; }
};

uint32_t cpu_isa();                              // isa:: bits this CPU (and OS) supports
bool kernel_supported(const KernelInfo& k);
std::span<const KernelInfo> available_kernels();  // every kernel, best first
// "" or "auto": the DEM_KERNEL environment variable if set, else the first supported kernel (with
// contact_history: the first supported one with a history_fn). Throws std::invalid_argument naming the kernel
// when it is unknown or unsupported here, or (contact_history) named but without contact history.
const KernelInfo& select_kernel(std::string_view requested, bool contact_history = false);

}  // namespace dem
