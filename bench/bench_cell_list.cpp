// Owns: the neighbour-list build benchmark (counting sort + permutation + half list) and the kernel traversal
// of a cell-sorted vs a randomly ordered particle array (what the sort buys). Not here: kernels' own sweep.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <string>

#include "bench_states.hpp"
#include "kernels/contact_kernel.hpp"
#include "engine/integrator.hpp"

namespace dem::bench {
namespace {

void build_bench(benchmark::State& st, std::size_t n) {
  const PackedState& s = packed_state(n);
  ParticleArrays p = s.dp.p;
  NeighborList nl;
  CellGrid grid;
  for (auto _ : st) {
    build_neighbor_list(p, s.dp.g, kDMax, kSkin, nl, grid);
    benchmark::DoNotOptimize(nl.neighbors.data());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(n));
}

// The packing with its grains in random memory order and the same pairs, re-indexed.
struct Shuffled {
  ParticleArrays p;
  NeighborList nl;
};
const Shuffled& shuffled_state(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Shuffled>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  const PackedState& s = packed_state(n);
  std::vector<uint32_t> order(n);  // new -> old
  std::iota(order.begin(), order.end(), 0u);
  Rng rng(5);
  for (std::size_t k = n - 1; k > 0; --k) std::swap(order[k], order[rng.next() % (k + 1)]);
  std::vector<uint32_t> inv(n);
  for (std::size_t k = 0; k < n; ++k) inv[order[k]] = static_cast<uint32_t>(k);
  slot = std::make_unique<Shuffled>();
  slot->p = s.dp.p;
  slot->p.permute(order);
  NeighborList& nl = slot->nl;
  nl.offsets.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (uint32_t q = s.nl.offsets[i]; q < s.nl.offsets[i + 1]; ++q) ++nl.offsets[inv[i] + 1];
  for (std::size_t i = 0; i < n; ++i) nl.offsets[i + 1] += nl.offsets[i];
  nl.neighbors.resize(s.nl.neighbors.size());
  nl.pair_i.resize(s.nl.neighbors.size());
  std::vector<uint32_t> fill(nl.offsets.begin(), nl.offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (uint32_t q = s.nl.offsets[i]; q < s.nl.offsets[i + 1]; ++q) {
      const uint32_t a = inv[i];
      nl.pair_i[fill[a]] = a;
      nl.neighbors[fill[a]++] = inv[s.nl.neighbors[q]];
    }
  return *slot;
}

void traversal_bench(benchmark::State& st, const KernelInfo* k, std::size_t n, bool sorted) {
  const PackedState& s = packed_state(n);
  const Shuffled* u = sorted ? nullptr : &shuffled_state(n);
  ParticleArrays p = sorted ? s.dp.p : u->p;
  const NeighborList& nl = sorted ? s.nl : u->nl;
  const ContactParams cp = make_contact_params(SimConfig{});
  KernelScratch scratch;
  for (auto _ : st) {  // the memory-order effect alone, one thread
    reset_forces(p, 1.0);
    k->fn(ContactLaw::kViscous)(p, nl, cp, PairState{}, nullptr, 1, scratch);
    benchmark::DoNotOptimize(p.fx.data());
  }
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(n));
}

const bool registered = [] {
  for (std::size_t n : {std::size_t{10000}, std::size_t{100000}, std::size_t{1000000}})
    benchmark::RegisterBenchmark(("neighbor_build/N:" + std::to_string(n)).c_str(), build_bench, n)->UseRealTime();
  for (const KernelInfo& k : available_kernels()) {
    if (!kernel_supported(k)) continue;
    for (bool sorted : {true, false})
      benchmark::RegisterBenchmark(("traversal/" + std::string(k.name) + (sorted ? "/sorted" : "/unsorted") +
                                    "/N:100000").c_str(),
                                   traversal_bench, &k, std::size_t{100000}, sorted)
          ->UseRealTime();
  }
  return true;
}();

}  // namespace
}  // namespace dem::bench
