// Owns: the whole-time-step benchmark on the flowing D = 14, N = 10920 silo (integration, exits and
// re-insertion, list rebuilds, kernel, walls, a contact-log sample every 100 steps), per kernel x threads, on
// two states: run_pile (the pile as a run makes it: the workload) and flowing_silo (from a dense packing).
// Not here: the kernel alone (bench_kernels.cpp).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "bench_states.hpp"
#include "kernels/contact_kernel.hpp"

namespace dem::bench {
namespace {

constexpr int64_t kSampleEvery = 100;  // [steps] analysis.sample_every default: contact logs on those steps

void step_bench(benchmark::State& st, const KernelInfo* k, int threads, bool run_pile) {
  Simulation sim(flowing_silo_config(std::string(k->name), threads), run_pile ? run_pile_state() : flowing_silo_state());
  sim.open_orifice();
  std::size_t logged = 0;
  sim.set_sampler(kSampleEvery, [&logged](const SampleView& v) { logged += v.pair_contacts.size(); });
  for (int s = 0; s < 200; ++s) sim.step();  // first list build and warm caches outside the timing
  const int64_t builds0 = sim.neighbor_list().builds;
  for (auto _ : st) sim.step();
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(sim.particles().size()));
  st.counters["steps_per_build"] =
      static_cast<double>(st.iterations()) / static_cast<double>(std::max<int64_t>(1, sim.neighbor_list().builds - builds0));
  const double n = static_cast<double>(sim.particles().size());
  st.counters["candidates_per_grain"] = static_cast<double>(sim.neighbor_list().pair_count()) / n;
  st.counters["contacts_per_grain"] =
      static_cast<double>(logged) / std::max(1.0, static_cast<double>((st.iterations() + 200) / kSampleEvery)) / n;
}

const bool registered = [] {
  for (const KernelInfo& k : available_kernels()) {
    if (!kernel_supported(k)) continue;
    for (int t : {1, 2}) {
      for (bool run_pile : {true, false}) {
        const std::string name = std::string(run_pile ? "step/run_pile_N10920/" : "step/flowing_silo_N10920/") +
                                 std::string(k.name) + "/threads:" + std::to_string(t);
        benchmark::RegisterBenchmark(name.c_str(), step_bench, &k, t, run_pile)->UseRealTime()->MinTime(2.0);
      }
    }
  }
  return true;
}();

}  // namespace
}  // namespace dem::bench
