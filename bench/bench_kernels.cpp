// Owns: the contact-kernel benchmark: every registered kernel x N in {1e3, 1e4, 1e5, 1e6} x threads {1, 2} on
// dense packings; items_per_second = grain force evaluations per second (particle-steps/s of the kernel alone).
// Not here: walls, integration, list builds (bench_step.cpp, bench_cell_list.cpp).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "bench_states.hpp"
#include "kernels/contact_kernel.hpp"
#include "engine/integrator.hpp"

namespace dem::bench {
namespace {

void kernel_bench(benchmark::State& st, const KernelInfo* k, std::size_t n, int threads, bool with_log) {
  const PackedState& s = packed_state(n);
  ParticleArrays p = s.dp.p;
  const ContactParams cp = make_contact_params(SimConfig{});
  std::vector<PairContact> log;
  KernelScratch scratch;
  for (auto _ : st) {
    reset_forces(p, 1.0);
    log.clear();
    k->fn(ContactLaw::kViscous)(p, s.nl, cp, PairState{}, with_log ? &log : nullptr, threads, scratch);
    benchmark::DoNotOptimize(p.fx.data());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(n));
  std::vector<PairContact> contacts;
  ParticleArrays q = s.dp.p;
  k->fn(ContactLaw::kViscous)(q, s.nl, cp, PairState{}, &contacts, 1, scratch);
  st.counters["contacts_per_grain"] = static_cast<double>(contacts.size()) / static_cast<double>(n);
  st.counters["candidates_per_grain"] = static_cast<double>(s.nl.pair_count()) / static_cast<double>(n);
}

const bool registered = [] {
  for (const KernelInfo& k : available_kernels()) {
    if (!kernel_supported(k)) continue;
    for (std::size_t n : {std::size_t{1000}, std::size_t{10000}, std::size_t{100000}, std::size_t{1000000}})
      for (int t : {1, 2}) {
        const std::string name = "kernel/" + std::string(k.name) + "/N:" + std::to_string(n) + "/threads:" +
                                 std::to_string(t);
        benchmark::RegisterBenchmark(name.c_str(), kernel_bench, &k, n, t, false)->UseRealTime();
      }
    // the sampling steps' cost: the same kernel filling the contact log
    benchmark::RegisterBenchmark(("kernel_log/" + std::string(k.name) + "/N:10000/threads:1").c_str(), kernel_bench,
                                 &k, std::size_t{10000}, 1, true)
        ->UseRealTime();
  }
  return true;
}();

}  // namespace
}  // namespace dem::bench

BENCHMARK_MAIN();  // the one main of silodem_bench (every bench_*.cpp registers into it)
