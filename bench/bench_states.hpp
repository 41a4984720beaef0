// Owns: the states the benchmarks run on, built in code: dense packings of N grains (tests/support/dense_packing.hpp)
// with their neighbour list, and a flowing D = 14 silo. Not here: timing (bench_*.cpp).
#pragma once
#include <map>
#include <memory>
#include <string>

#include "support/dense_packing.hpp"
#include "engine/cell_list.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"

namespace dem::bench {

constexpr double kDMax = 1.1;  // [d] largest diameter (docs/MODEL.md: d in [0.9, 1.1])
constexpr double kSkin = 0.2;  // [d] the default neighbor.skin

// Width [d] that keeps a packing of n grains ~2.5x as tall as wide or less (cells stay square-ish in memory).
inline int packing_width(std::size_t n) {
  if (n <= 2000) return 40;
  if (n <= 20000) return 100;
  if (n <= 200000) return 200;
  return 1000;
}

struct PackedState {
  test::DensePacking dp;  // in cell order after the build
  NeighborList nl;
};

// One packing per n, built on first use (a 1e6 packing takes ~1 s).
inline const PackedState& packed_state(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<PackedState>> cache;
  auto& slot = cache[n];
  if (!slot) {
    slot = std::make_unique<PackedState>(PackedState{test::dense_packing(n, packing_width(n), 14.0, 2024 + n), {}});
    CellGrid grid;
    build_neighbor_list(slot->dp.p, slot->dp.g, kDMax, kSkin, slot->nl, grid);
  }
  return *slot;
}

// The LAMMPS comparison silo (W = 40, D = 14, N = 10920) flowing: a dense packing as tall as the settled
// pile (~245 d), orifice open, 2 time units of discharge with re-insertion so the outlet flow is established.
inline SimConfig flowing_silo_config(const std::string& kernel, int threads) {
  SimConfig cfg;
  cfg.silo_width = 40.0;
  cfg.silo_orifice_width = 14.0;
  cfg.particles_count = 10920;
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  return cfg;
}

inline const ParticleArrays& flowing_silo_state() {
  static std::unique_ptr<ParticleArrays> state;
  if (!state) {
    const SimConfig cfg = flowing_silo_config("auto", 1);
    Simulation sim(cfg, test::dense_packing(10920, 40, 14.0, 99).p);
    sim.open_orifice();
    constexpr int kTransientSteps = 20000;  // 2 time units: the model's outlet flow is established within ~1
    for (int s = 0; s < kTransientSteps; ++s) sim.step();
    state = std::make_unique<ParticleArrays>(sim.particles());
  }
  return *state;
}

// The same silo as a run makes it (the workload the engine is for): the config's own fill (fill.protocol
// "dense", settled to fill.ke_threshold), the orifice opened, then 2 time units of discharge with re-insertion.
// ~2.5 half-list candidates and ~1.3 contacts per grain (the dense packing above: ~2.9 and ~0.8). Built once
// per process (~60k steps: ~30 s on one idle core).
inline const ParticleArrays& run_pile_state() {
  static std::unique_ptr<ParticleArrays> state;
  if (!state) {
    const SimConfig cfg = flowing_silo_config("auto", 1);
    Simulation sim(cfg);
    settle_fill(sim, /*quiet=*/true);
    sim.open_orifice();
    constexpr int kTransientSteps = 20000;  // 2 time units: SPEC's outlet flow is established within ~1
    for (int s = 0; s < kTransientSteps; ++s) sim.step();
    state = std::make_unique<ParticleArrays>(sim.particles());
  }
  return *state;
}

}  // namespace dem::bench
