// Owns: checks of the sorted cell list and half neighbour list against a brute-force O(N^2) oracle,
// and that the cell sort permutes every array consistently. Not here: forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "engine/cell_list.hpp"
#include "core/config.hpp"
#include "engine/insertion.hpp"
#include "core/rng.hpp"

namespace dem {
namespace {

// Random polydisperse grains (overlaps allowed: the list is purely geometric), concentrated near the
// walls, the base and the orifice edges as well as in the bulk, some below the base in the orifice.
ParticleArrays random_grains(std::size_t n, uint64_t seed, const SiloGeometry& g) {
  Rng rng(seed);
  ParticleArrays p;
  const double hw = 0.5 * g.width;
  for (std::size_t k = 0; k < n; ++k) {
    double x = rng.uniform(-hw + 0.3, hw - 0.3), y = rng.uniform(-g.exit_depth, 30.0);
    switch (k % 4) {
      case 0: x = (rng.uniform() < 0.5 ? -hw : hw) + rng.uniform(-0.6, 0.6); break;   // side walls
      case 1: y = rng.uniform(-0.7, 0.7); break;                                        // base
      case 2: x = (rng.uniform() < 0.5 ? -1 : 1) * g.half_open() + rng.uniform(-0.7, 0.7);  // edges
              y = rng.uniform(-0.7, 0.7); break;
      default: break;
    }
    p.add(x, y, rng.uniform(0.9, 1.1), 1.0, static_cast<int32_t>(k));
  }
  return p;
}

std::set<std::pair<int32_t, int32_t>> brute_force_pairs(const ParticleArrays& p, double skin) {
  std::set<std::pair<int32_t, int32_t>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy < cut * cut) out.insert(std::minmax(p.id[i], p.id[j]));
    }
  return out;
}

TEST(CellList, HalfListHoldsExactlyThePairsWithinCutoff) {
  SiloGeometry g{20.0, 6.0, 5.0, true};
  for (uint64_t seed : {1u, 2u, 3u}) {
    for (double skin : {0.05, 0.2, 0.5}) {
      ParticleArrays p = random_grains(1500, seed, g);
      const auto expected = brute_force_pairs(p, skin);
      NeighborList nl;
      CellGrid grid;
      build_neighbor_list(p, g, 1.1, skin, nl, grid);
      std::set<std::pair<int32_t, int32_t>> got;
      for (std::size_t i = 0; i < p.size(); ++i)
        for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
          const auto pr = std::minmax(p.id[i], p.id[nl.neighbors[k]]);
          EXPECT_TRUE(got.insert(pr).second) << "pair listed twice";
        }
      EXPECT_EQ(got, expected) << "seed " << seed << " skin " << skin;
    }
  }
}

TEST(CellList, WallCandidatesIncludeEveryGrainTouchingAWall) {
  SiloGeometry g{20.0, 6.0, 5.0, true};
  ParticleArrays p = random_grains(2000, 9, g);
  NeighborList nl;
  CellGrid grid;
  build_neighbor_list(p, g, 1.1, 0.2, nl, grid);
  std::set<uint32_t> cand(nl.wall_candidates.begin(), nl.wall_candidates.end());
  const double hw = 10.0, ho = 3.0;
  for (uint32_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i], x = p.x[i], y = p.y[i];
    const bool side = x - r < -hw || x + r > hw;
    const bool base = std::fabs(y) < r && std::fabs(x) >= ho;
    const bool edge = std::hypot(x - ho, y) < r || std::hypot(x + ho, y) < r;
    if (side || base || edge) EXPECT_TRUE(cand.count(i)) << "grain " << p.id[i] << " at " << x << "," << y;
  }
}

TEST(CellList, SortPermutesEveryArrayConsistently) {
  SiloGeometry g{20.0, 6.0, 5.0, true};
  ParticleArrays p = random_grains(3000, 4, g);
  for (std::size_t i = 0; i < p.size(); ++i) {  // give every field a value derived from the id
    const double k = p.id[i];
    p.vx[i] = k + 0.1; p.vy[i] = k + 0.2; p.omega[i] = k + 0.3; p.fx[i] = k + 0.4; p.fy[i] = k + 0.5;
    p.torque[i] = k + 0.6; p.fx_old[i] = k + 0.7; p.fy_old[i] = k + 0.8; p.torque_old[i] = k + 0.9;
    p.reinserted[i] = static_cast<uint8_t>(p.id[i] % 2);
  }
  const ParticleArrays before = p;
  NeighborList nl;
  CellGrid grid;
  build_neighbor_list(p, g, 1.1, 0.2, nl, grid);
  std::vector<bool> seen(p.size(), false);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto id = static_cast<std::size_t>(p.id[i]);
    ASSERT_FALSE(seen[id]);
    seen[id] = true;
    const double k = p.id[i];
    EXPECT_EQ(p.x[i], before.x[id]); EXPECT_EQ(p.y[i], before.y[id]);
    EXPECT_EQ(p.radius[i], before.radius[id]); EXPECT_EQ(p.mass[i], before.mass[id]);
    EXPECT_EQ(p.inv_mass[i], before.inv_mass[id]); EXPECT_EQ(p.inv_inertia[i], before.inv_inertia[id]);
    EXPECT_EQ(p.vx[i], k + 0.1); EXPECT_EQ(p.vy[i], k + 0.2); EXPECT_EQ(p.omega[i], k + 0.3);
    EXPECT_EQ(p.fx[i], k + 0.4); EXPECT_EQ(p.fy[i], k + 0.5); EXPECT_EQ(p.torque[i], k + 0.6);
    EXPECT_EQ(p.fx_old[i], k + 0.7); EXPECT_EQ(p.fy_old[i], k + 0.8); EXPECT_EQ(p.torque_old[i], k + 0.9);
    EXPECT_EQ(p.reinserted[i], p.id[i] % 2);
  }
  // memory order is cell order: cell index never decreases
  int last = -1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int cx = std::clamp(static_cast<int>((p.x[i] - grid.x0) / grid.cell), 0, grid.nx - 1);
    const int cy = std::clamp(static_cast<int>((p.y[i] - grid.y0) / grid.cell), 0, grid.ny - 1);
    EXPECT_GE(cy * grid.nx + cx, last);
    last = cy * grid.nx + cx;
  }
}

TEST(CellList, RebuildTriggersAtHalfSkin) {
  SiloGeometry g{20.0, 6.0, 5.0, true};
  ParticleArrays p = random_grains(100, 5, g);
  NeighborList nl;
  CellGrid grid;
  build_neighbor_list(p, g, 1.1, 0.2, nl, grid);
  EXPECT_FALSE(nl.needs_rebuild(p));
  p.x[17] += 0.099;
  EXPECT_FALSE(nl.needs_rebuild(p));
  p.x[17] += 0.002;
  EXPECT_TRUE(nl.needs_rebuild(p));
}

}  // namespace
}  // namespace dem
