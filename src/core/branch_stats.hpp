// Owns: counters of the parallel branches that ran (the OpenMP forks of the pair pipeline and of the
// integrator loops, the pair pipeline's cross-thread spills), so a test can prove that it reached the
// threaded code it claims to cover. Not here: the branches themselves (kernels/pair_pipeline.cpp,
// engine/integrator.cpp). Cost: one relaxed atomic add per call, outside the parallel regions.
#pragma once
#include <cstdint>

namespace dem::branch_stats {

enum class Branch : unsigned {
  kPairsThreaded,       // run_pair_pipeline split its rows over > 1 threads
  kPairSpills,          // ... and a contact's j-side went to a later thread's rows (the serial spill pass)
  kDriftThreaded,       // kick_drift_reset ran its loop on > 1 threads
  kKickThreaded,        // kick ran its loop on > 1 threads
  kCount
};

struct Count {
  uint64_t runs = 0;    // calls that took the branch (kPairSpills: spilled contacts)
  int max_threads = 0;  // the largest team it ran with
};

void record(Branch b, int threads, uint64_t runs = 1) noexcept;
Count get(Branch b) noexcept;
void reset() noexcept;
const char* name(Branch b) noexcept;

}  // namespace dem::branch_stats
