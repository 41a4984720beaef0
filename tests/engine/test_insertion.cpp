// Owns: checks of the random fill and of continuous discharge: grains that fall through the orifice are
// reinserted without overlap, N and the exit count stay consistent. Not here: settling physics.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/config.hpp"
#include "engine/insertion.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

double min_gap(const ParticleArrays& p, std::size_t i) {
  double gap = 1e300;
  for (std::size_t j = 0; j < p.size(); ++j)
    if (j != i) gap = std::min(gap, std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]) - p.radius[i] - p.radius[j]);
  return gap;
}

TEST(Insertion, RandomFillHasNoOverlapAndTheRightSizes) {
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  Rng rng(3);
  const ParticleArrays p = random_fill(cfg, rng);
  ASSERT_EQ(p.size(), static_cast<std::size_t>(cfg.particles_count));
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(2 * p.radius[i], cfg.particles_diameter_min);
    EXPECT_LE(2 * p.radius[i], cfg.particles_diameter_max);
    EXPECT_GE(min_gap(p, i), 0.0);
    EXPECT_GE(p.x[i] - p.radius[i], -0.5 * cfg.silo_width);
    EXPECT_LE(p.x[i] + p.radius[i], 0.5 * cfg.silo_width);
    EXPECT_GE(p.y[i] - p.radius[i], 0.0);
  }
  Rng other(4);
  EXPECT_NE(random_fill(cfg, other).x[0], p.x[0]);  // each seed its own fill
}

TEST(Insertion, ExitedGrainsAreReinsertedWithoutOverlapAndCounted) {
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  cfg.run_kernel = "scalar";
  Simulation sim(cfg);
  settle_fill(sim, true);
  sim.open_orifice();
  const std::size_t n = sim.particles().size();
  std::size_t checked = 0;
  for (int k = 0; k < 35000; ++k) {
    const std::size_t before = sim.exits().size();
    sim.step();
    ASSERT_EQ(sim.particles().size(), n);
    for (std::size_t e = before; e < sim.exits().size(); ++e) {
      const int32_t id = sim.exits()[e].id;
      const auto& p = sim.particles();
      std::size_t i = 0;
      while (p.id[i] != id) ++i;
      // re-inserted this step: in the band, at rest, not overlapping anyone (it may have moved dt since)
      EXPECT_GE(p.y[i], sim.band_lo());
      EXPECT_LE(p.y[i], sim.band_lo() + cfg.insertion_band_height);
      EXPECT_NEAR(p.vx[i], 0.0, 1e-2);
      EXPECT_GE(min_gap(p, i), -1e-9);
      EXPECT_EQ(p.reinserted[i], 1);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10u) << "the tiny silo should drain some grains in 3.5 time units";
  // every id still present exactly once
  std::set<int32_t> ids(sim.particles().id.begin(), sim.particles().id.end());
  EXPECT_EQ(ids.size(), n);
  // grains below the exit are never left in the domain
  for (std::size_t i = 0; i < n; ++i) EXPECT_GE(sim.particles().y[i], -cfg.silo_exit_depth - 0.01);
}

TEST(Insertion, AFullBandIsAnErrorNotAnOverlap) {
  ParticleArrays p;
  for (int k = 0; k < 10; ++k) p.add(-4.5 + k, 10.5, 1.0, 1.0, k);  // a full row blocks a 1-tall band
  p.add(0.0, -10.0, 1.0, 1.0, 10);
  Rng rng(1);
  EXPECT_THROW(reinsert_grain(p, 10, 5.0, 10.0, 1.0, 500, 1.1, rng), InsertionError);
}

}  // namespace
}  // namespace dem
