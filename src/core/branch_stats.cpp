// Owns: the counters' storage (process-wide atomics).
// Not here: which branches report (their own files).
#include "core/branch_stats.hpp"

#include <atomic>

namespace dem::branch_stats {
namespace {

constexpr unsigned kN = static_cast<unsigned>(Branch::kCount);
std::atomic<uint64_t> g_runs[kN];
std::atomic<int> g_max_threads[kN];

}  // namespace

void record(Branch b, int threads, uint64_t runs) noexcept {
  const unsigned k = static_cast<unsigned>(b);
  g_runs[k].fetch_add(runs, std::memory_order_relaxed);
  int seen = g_max_threads[k].load(std::memory_order_relaxed);
  while (threads > seen && !g_max_threads[k].compare_exchange_weak(seen, threads, std::memory_order_relaxed)) {
  }
}

Count get(Branch b) noexcept {
  const unsigned k = static_cast<unsigned>(b);
  return {g_runs[k].load(std::memory_order_relaxed), g_max_threads[k].load(std::memory_order_relaxed)};
}

void reset() noexcept {
  for (unsigned k = 0; k < kN; ++k) {
    g_runs[k].store(0, std::memory_order_relaxed);
    g_max_threads[k].store(0, std::memory_order_relaxed);
  }
}

const char* name(Branch b) noexcept {
  switch (b) {
    case Branch::kPairsThreaded: return "pair pipeline, threaded";
    case Branch::kPairSpills: return "pair pipeline, cross-thread spills";
    case Branch::kDriftThreaded: return "integrator kick_drift_reset, threaded";
    case Branch::kKickThreaded: return "integrator kick, threaded";
    case Branch::kCount: break;
  }
  return "?";
}

}  // namespace dem::branch_stats
