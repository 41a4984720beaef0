// Owns: the whole-time-step benchmark on the flowing D = 14, N = 10920 silo (integration, exits and
// re-insertion, list rebuilds, kernel, walls, a contact-log sample every 100 steps), per kernel x threads.
// Not here: the kernel alone (bench_kernels.cpp).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "bench_states.hpp"
#include "kernels/contact_kernel.hpp"

namespace dem::bench {
namespace {

constexpr int64_t kSampleEvery = 100;  // [steps] analysis.sample_every default: contact logs on those steps

void step_bench(benchmark::State& st, const KernelInfo* k, int threads) {
  Simulation sim(flowing_silo_config(std::string(k->name), threads), flowing_silo_state());
  sim.open_orifice();
  std::size_t logged = 0;
  sim.set_sampler(kSampleEvery, [&logged](const SampleView& v) { logged += v.pair_contacts.size(); });
  for (int s = 0; s < 200; ++s) sim.step();  // first list build and warm caches outside the timing
  const int64_t builds0 = sim.neighbor_list().builds;
  for (auto _ : st) sim.step();
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(sim.particles().size()));
  st.counters["steps_per_build"] =
      static_cast<double>(st.iterations()) / static_cast<double>(std::max<int64_t>(1, sim.neighbor_list().builds - builds0));
  benchmark::DoNotOptimize(logged);
}

const bool registered = [] {
  for (const KernelInfo& k : available_kernels()) {
    if (!kernel_supported(k)) continue;
    for (int t : {1, 2}) {
      const std::string name = "step/flowing_silo_N10920/" + std::string(k.name) + "/threads:" + std::to_string(t);
      benchmark::RegisterBenchmark(name.c_str(), step_bench, &k, t)->UseRealTime()->MinTime(2.0);
    }
  }
  return true;
}();

}  // namespace
}  // namespace dem::bench
