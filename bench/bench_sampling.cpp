// Owns: the benchmark of one analysis sample (CgAccumulators::add_sample) on a real flowing D = 14, N = 10920
// state and its logged contacts, with the sums' cache lines evicted between samples (as the 100 steps between
// two samples of a run do) or kept hot. Not here: the step itself (bench_step.cpp), the kernels (bench_kernels.cpp).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "analysis/cg_accumulators.hpp"
#include "bench_states.hpp"

namespace dem::bench {
namespace {

struct CapturedSample {
  ParticleArrays p;
  std::vector<PairContact> pairs;
  std::vector<WallContact> walls;
  analysis::BinGrid grid;
};

// The run pile (bench_states.hpp) one list build and 100 steps on, sampled as a run samples it: the arrays in
// the cell order of the last build, the contacts in the kernel's log order, the grid up to the pile top.
const CapturedSample& captured_sample() {
  static std::unique_ptr<CapturedSample> s;
  if (!s) {
    s = std::make_unique<CapturedSample>();
    const SimConfig cfg = flowing_silo_config("auto", 1);
    Simulation sim(cfg, run_pile_state());
    sim.open_orifice();
    sim.set_sampler(100, [&](const SampleView& v) {
      s->p = v.particles;
      s->pairs = v.pair_contacts;
      s->walls = v.wall_contacts;
    });
    for (int k = 0; k < 100; ++k) sim.step();
    double y_top = 0.0;
    for (std::size_t i = 0; i < s->p.size(); ++i)
      if (s->p.y[i] < sim.band_lo()) y_top = std::max(y_top, s->p.y[i] + s->p.radius[i]);
    s->grid = analysis::BinGrid::make(cfg.analysis_bin_width, cfg.silo_width, cfg.silo_orifice_width,
                                      cfg.silo_exit_depth, y_top);
  }
  return *s;
}

// Larger than any L3 a 2-core share sees: reading it between samples evicts the sums.
void evict_caches() {
  static std::vector<double> junk(8u << 20, 1.0);  // 64 MB
  double acc = 0.0;
  for (std::size_t k = 0; k < junk.size(); k += 8) acc += junk[k];
  benchmark::DoNotOptimize(acc);
}

void sample_bench(benchmark::State& st, bool cold, bool contacts) {
  const CapturedSample& s = captured_sample();
  const std::vector<PairContact> no_pairs;
  const std::vector<WallContact> no_walls;
  analysis::CgAccumulators acc;
  acc.reset(s.grid);
  acc.add_sample(s.p, s.pairs, s.walls);  // first touch of the sums outside the timing
  for (auto _ : st) {
    if (cold) {
      st.PauseTiming();
      evict_caches();
      st.ResumeTiming();
    }
    if (contacts) acc.add_sample(s.p, s.pairs, s.walls);
    else acc.add_sample(s.p, no_pairs, no_walls);
  }
  benchmark::DoNotOptimize(acc.sum(0, 0));
  st.SetItemsProcessed(static_cast<int64_t>(st.iterations()) * static_cast<int64_t>(s.p.size()));
  st.counters["grains"] = static_cast<double>(s.p.size());
  st.counters["pairs"] = static_cast<double>(s.pairs.size());
  st.counters["walls"] = static_cast<double>(s.walls.size());
  st.counters["bins"] = static_cast<double>(s.grid.size());
}

// sample/*/grains+contacts is what a run pays per sample; sample/*/grains the grain pass alone (the contact
// pass is the difference). cold: the sums evicted before every sample (a run's case), hot: left in cache.
const bool registered = [] {
  for (bool cold : {true, false})
    for (bool contacts : {true, false}) {
      const std::string name = std::string("sample/run_pile_N10920/") + (cold ? "cold/" : "hot/") +
                               (contacts ? "grains+contacts" : "grains");
      benchmark::RegisterBenchmark(name.c_str(), sample_bench, cold, contacts)->Unit(benchmark::kMicrosecond);
    }
  return true;
}();

}  // namespace
}  // namespace dem::bench
