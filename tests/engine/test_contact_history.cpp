// Owns: the bookkeeping of the tangential springs (engine/contact_history.hpp): kept by grain ids across a list
// rebuild and a reordering of memory (bit for bit, signs following the pair's orientation), forgotten for a
// reinserted grain and for a contact that opened (pairs and walls), restore's refusals; through the Simulation,
// a forced rebuild every step follows the ordinary schedule; the keys' decoding; ContactState's no-op for the
// viscous law.
// Not here: the law (test_tangential_spring.cpp), kernels against scalar (tests/kernels).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "engine/cell_list.hpp"
#include "engine/contact_history.hpp"
#include "engine/contact_state.hpp"
#include "engine/integrator.hpp"
#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"
#include "sim/state_hash.hpp"
#include "support/dense_packing.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

ContactParams spring_params(const char* rolling = "none") {
  SimConfig cfg;
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  cfg.contact_rolling = rolling;
  return make_contact_params(cfg);
}

// A dense packing whose every touching pair got a spring from one step of the scalar history kernel with
// random velocities (so every spring differs); with rolling, a rolling displacement too (kSpringRolling).
struct SprungPacking {
  test::DensePacking dp = test::dense_packing(400, 20, 6.0, 5);
  NeighborList nl;
  CellGrid grid;
  ContactHistory h;
  bool rolling;
  explicit SprungPacking(bool with_rolling = false) : rolling(with_rolling) {
    for (std::size_t i = 0; i < dp.p.size(); ++i) {
      dp.p.vx[i] = 0.01 * std::sin(3.0 * i);
      dp.p.vy[i] = 0.01 * std::cos(5.0 * i);
      dp.p.omega[i] = 0.02 * std::sin(7.0 * i);
    }
    build_neighbor_list(dp.p, dp.g, 1.1, 0.2, nl, grid);
    h.bind(dp.p, nl);
    forces(1e-4);
  }
  // One call of the scalar history kernel; returns each contact's force on its lower-id grain, by pair key.
  std::vector<ShearSpring> forces(double dt) {
    KernelScratch scratch;
    std::vector<PairContact> log;
    reset_forces(dp.p, 0.0);
    const PairState state{h.pair_x(), h.pair_y(), dt, h.pair_roll()};
    if (rolling) kernels::scalar::compute<ContactLaw::kSpringRolling>(dp.p, nl, spring_params("sds"), state, &log, 1, scratch);
    else kernels::scalar::compute<ContactLaw::kSpring>(dp.p, nl, spring_params(), state, &log, 1, scratch);
    std::vector<ShearSpring> by_pair;
    for (const PairContact& c : log) {
      const int32_t a = dp.p.id[c.i], b = dp.p.id[c.j];
      const double sign = a < b ? 1.0 : -1.0;
      by_pair.push_back({pair_key(a, b), sign * c.fx, sign * c.fy});
    }
    std::sort(by_pair.begin(), by_pair.end(), [](const auto& u, const auto& v) { return u.key < v.key; });
    return by_pair;
  }
};

bool same(const std::vector<ShearSpring>& a, const std::vector<ShearSpring>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const auto& u, const auto& v) {
           return u.key == v.key && u.x == v.x && u.y == v.y && u.roll == v.roll;
         });
}

TEST(ContactHistory, KeptByIdsAcrossARebuildThatReordersMemory) {
  SprungPacking s;
  const ContactHistoryState saved = s.h.state(s.dp.p, s.nl);
  ASSERT_GT(saved.pairs.size(), 300u) << "the packing must have many springs";
  const std::vector<ShearSpring> f_before = s.forces(0.0);  // dt = 0: the springs as they are
  const ContactHistoryState before = s.h.state(s.dp.p, s.nl);
  // Reverse memory order (so pairs in one cell flip their orientation i < j), then rebuild: the cell sort
  // reorders again.
  s.h.unbind(s.dp.p, s.nl);
  std::vector<uint32_t> reverse(s.dp.p.size());
  std::iota(reverse.rbegin(), reverse.rend(), 0u);
  const std::vector<int32_t> ids_before(s.dp.p.id.begin(), s.dp.p.id.end());
  s.dp.p.permute(reverse);
  build_neighbor_list(s.dp.p, s.dp.g, 1.1, 0.2, s.nl, s.grid);
  EXPECT_FALSE(std::equal(ids_before.begin(), ids_before.end(), s.dp.p.id.begin())) << "memory order must change";
  s.h.bind(s.dp.p, s.nl);
  EXPECT_TRUE(same(s.h.state(s.dp.p, s.nl).pairs, before.pairs)) << "same springs by id, bit for bit";
  // The saved springs on the new list give every contact the force it had, bit for bit.
  s.h.restore(saved, s.dp.p.size());
  s.h.bind(s.dp.p, s.nl);
  const std::vector<ShearSpring> f_after = s.forces(0.0);
  EXPECT_TRUE(same(f_after, f_before));
}

TEST(ContactHistory, OpenedContactsAndReinsertedGrainsForgetTheirSprings) {
  SprungPacking s;
  const ContactHistoryState before = s.h.state(s.dp.p, s.nl);
  // The grain of the first spring's row: its springs go, the others stay (bound); then another's (unbound).
  std::size_t g0 = 0;
  while (s.nl.offsets[g0 + 1] == s.nl.offsets[g0] || s.h.pair_x()[s.nl.offsets[g0]] == 0.0) ++g0;
  const int32_t id0 = s.dp.p.id[g0];
  auto involves = [](const ShearSpring& e, int32_t id) {
    return (e.key >> 32) == static_cast<uint64_t>(id) || (e.key & 0xffffffffu) == static_cast<uint64_t>(id);
  };
  std::vector<ShearSpring> expected;
  for (const auto& e : before.pairs)
    if (!involves(e, id0)) expected.push_back(e);
  ASSERT_LT(expected.size(), before.pairs.size()) << "the grain must have springs";
  s.h.forget_grain(s.dp.p, s.nl, g0);
  EXPECT_TRUE(same(s.h.state(s.dp.p, s.nl).pairs, expected));
  const int32_t id1 = s.dp.p.id[g0 + 1];
  s.h.unbind(s.dp.p, s.nl);
  s.h.forget_grain(s.dp.p, s.nl, g0 + 1);
  std::erase_if(expected, [&](const ShearSpring& e) { return involves(e, id1); });
  EXPECT_TRUE(same(s.h.state(s.dp.p, s.nl).pairs, expected));
  s.h.bind(s.dp.p, s.nl);
  // Spread the packing apart: every contact opens, and one step forgets them all.
  for (std::size_t i = 0; i < s.dp.p.size(); ++i) {
    s.dp.p.x[i] *= 1.5;
    s.dp.p.y[i] *= 1.5;
  }
  s.forces(1e-4);
  EXPECT_TRUE(s.h.state(s.dp.p, s.nl).pairs.empty());
}

// The rolling displacements (contact.rolling = "sds") ride with the shear ones: by ids across a rebuild that
// reorders memory (the sign of s along t = z x n following the pair's orientation), so the next step advances
// every contact's displacement bit for bit as without the rebuild; gone when the contacts open.
TEST(ContactHistory, RollingDisplacementsKeptByIdsAcrossARebuildAndForgottenWhenOpened) {
  SprungPacking s(true);
  const ContactHistoryState saved = s.h.state(s.dp.p, s.nl);
  ASSERT_GT(std::count_if(saved.pairs.begin(), saved.pairs.end(), [](const ShearSpring& e) { return e.roll != 0.0; }),
            300) << "the packing must have many rolling displacements";
  s.forces(1e-4);
  const ContactHistoryState stepped = s.h.state(s.dp.p, s.nl);
  s.h.restore(saved, s.dp.p.size());
  s.h.bind(s.dp.p, s.nl);
  s.h.unbind(s.dp.p, s.nl);
  std::vector<uint32_t> reverse(s.dp.p.size());
  std::iota(reverse.rbegin(), reverse.rend(), 0u);
  s.dp.p.permute(reverse);
  build_neighbor_list(s.dp.p, s.dp.g, 1.1, 0.2, s.nl, s.grid);
  s.h.bind(s.dp.p, s.nl);
  EXPECT_TRUE(same(s.h.state(s.dp.p, s.nl).pairs, saved.pairs)) << "same displacements by id, bit for bit";
  s.forces(1e-4);
  EXPECT_TRUE(same(s.h.state(s.dp.p, s.nl).pairs, stepped.pairs)) << "and the same step from them";
  for (std::size_t i = 0; i < s.dp.p.size(); ++i) {
    s.dp.p.x[i] *= 1.5;
    s.dp.p.y[i] *= 1.5;
  }
  s.forces(1e-4);
  EXPECT_TRUE(s.h.state(s.dp.p, s.nl).pairs.empty());
}

TEST(ContactHistory, WallSpringsLiveWhileTheirContactDoes) {
  WallSprings w;
  w.find(wall_key(3, 2)).x = 1.0;
  w.find(wall_key(1, 5)).y = 2.0;
  w.finish_step();
  ASSERT_EQ(w.springs().size(), 2u);
  EXPECT_EQ(w.springs()[0].key, wall_key(1, 5)) << "sorted by key";
  EXPECT_EQ(w.find(wall_key(3, 2)).x, 1.0) << "found again the next step";
  w.finish_step();  // (1, 5) was not touched: its contact opened
  ASSERT_EQ(w.springs().size(), 1u);
  w.forget_grain(3);
  EXPECT_TRUE(w.springs().empty());
}

TEST(ContactHistory, RestoreRefusesSpringsThatDoNotFit) {
  ContactHistory h;
  EXPECT_THROW(h.restore({{{pair_key(1, 0), 0.1, 0.0}, {pair_key(0, 1), 0.1, 0.0}}, {}}, 4), std::invalid_argument);
  EXPECT_THROW(h.restore({{{pair_key(0, 9), 0.1, 0.0}}, {}}, 4), std::invalid_argument);
  EXPECT_THROW(h.restore({{{pair_key(2, 2), 0.1, 0.0}}, {}}, 4), std::invalid_argument);
  EXPECT_THROW(h.restore({{}, {{wall_key(7, 0), 0.1, 0.0}}}, 4), std::invalid_argument);
  EXPECT_NO_THROW(h.restore({{{pair_key(0, 3), 0.1, 0.0}}, {{wall_key(3, 0), 0.1, 0.0}}}, 4));
}

// The keys are built and read in contact_history.hpp alone: what pair_key and wall_key put in, pair_ids and
// wall_key_grain give back, and a wall key whose grain bits do not fit an id (a corrupt checkpoint) is refused,
// not read as the id its low bits name.
TEST(ContactHistory, KeysGiveBackTheirGrains) {
  const PairIds ids = pair_ids(pair_key(70000, 5));
  EXPECT_EQ(ids.lo, 5u);
  EXPECT_EQ(ids.hi, 70000u);
  EXPECT_EQ(pair_ids(pair_key(5, 70000)).lo, 5u) << "whichever comes first in memory";
  EXPECT_TRUE(pair_key_has(pair_key(3, 9), 9));
  EXPECT_FALSE(pair_key_has(pair_key(3, 9), 4));
  EXPECT_EQ(wall_key_grain(wall_key(123456, 7)), 123456u);
  ContactHistory h;
  EXPECT_THROW(h.restore({{}, {{(uint64_t{1} << 40) | wall_key(2, 0), 0.1, 0.0}}}, 4), std::invalid_argument);
}

// The step's view of the law's state: for the viscous law the rebuild, reinsertion and checkpoint calls keep
// nothing and the kernels and walls get empty views; for the spring law bind gives each list entry a spring.
TEST(ContactHistory, ContactStateKeepsStateOnlyForALawWithIt) {
  SprungPacking s;
  ContactState viscous(contact_law(make_contact_params(SimConfig{})));
  ASSERT_EQ(viscous.law(), ContactLaw::kViscous);
  viscous.bind(s.dp.p, s.nl);
  EXPECT_EQ(viscous.pairs(1e-4).shear_x, nullptr);
  EXPECT_EQ(viscous.walls(1e-4).springs, nullptr);
  EXPECT_TRUE(viscous.saved(s.dp.p, s.nl).pairs.empty());
  ContactState spring(contact_law(spring_params()));
  ASSERT_EQ(spring.law(), ContactLaw::kSpring);
  spring.restore(s.h.state(s.dp.p, s.nl), s.dp.p.size());
  spring.bind(s.dp.p, s.nl);
  const PairState pairs = spring.pairs(1e-4);
  ASSERT_NE(pairs.shear_x, nullptr);
  EXPECT_EQ(pairs.dt, 1e-4);
  EXPECT_EQ(spring.walls(1e-4).law, ContactLaw::kSpring);
  EXPECT_NE(spring.walls(1e-4).springs, nullptr);
  const std::vector<ShearSpring> want = s.h.state(s.dp.p, s.nl).pairs, got = spring.saved(s.dp.p, s.nl).pairs;
  ASSERT_GT(want.size(), 50u);
  ASSERT_EQ(got.size(), want.size()) << "the springs, bound and read back";
  for (std::size_t q = 0; q < want.size(); ++q) {
    EXPECT_EQ(got[q].key, want[q].key);
    EXPECT_EQ(got[q].x, want[q].x);
  }
}

// The step pipeline: forcing a rebuild every step (each sorts memory into cells again and moves every spring)
// follows the ordinary schedule's run, walls included. Not bit for bit: a re-sort changes the order in which
// a grain's contact forces are summed (a few ulp, as with threads); the bounds are test_kernel_equivalence.cpp's
// for reordered sums (1e-12 d, and 1e-12 d for the springs), while a lost or misplaced spring moves a grain by
// its spring force's impulse, orders above them.
TEST(ContactHistory, ForcedRebuildsEveryStepFollowTheOrdinarySchedule) {
  const test::DensePacking dp = test::dense_packing(300, 16, 6.0, 9);
  auto run = [&](bool force) {
    SimConfig cfg;
    cfg.silo_width = dp.g.width;
    cfg.silo_orifice_width = dp.g.orifice_width;
    cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
    cfg.run_kernel = "scalar";
    Simulation sim(cfg, dp.p);
    sim.open_orifice();
    for (int s = 0; s < 300; ++s) {
      if (force) sim.force_rebuild();
      sim.step();
    }
    return std::make_pair(sim.particles(), sim.contact_history());
  };
  const auto [p_plain, springs_plain] = run(false);
  const auto [p_forced, springs_forced] = run(true);
  EXPECT_GT(springs_plain.pairs.size(), 20u);
  EXPECT_GE(springs_plain.walls.size(), 1u);
  std::vector<std::size_t> at(p_forced.size());
  for (std::size_t q = 0; q < p_forced.size(); ++q) at[static_cast<std::size_t>(p_forced.id[q])] = q;
  double dx = 0.0;
  for (std::size_t q = 0; q < p_plain.size(); ++q) {
    const std::size_t g = at[static_cast<std::size_t>(p_plain.id[q])];
    dx = std::max({dx, std::fabs(p_plain.x[q] - p_forced.x[g]), std::fabs(p_plain.y[q] - p_forced.y[g])});
  }
  EXPECT_LE(dx, 1e-12);
  auto close = [](const std::vector<ShearSpring>& a, const std::vector<ShearSpring>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (a[k].key != b[k].key || std::fabs(a[k].x - b[k].x) > 1e-12 || std::fabs(a[k].y - b[k].y) > 1e-12) return false;
    return true;
  };
  EXPECT_TRUE(close(springs_plain.pairs, springs_forced.pairs));
  EXPECT_TRUE(close(springs_plain.walls, springs_forced.walls));
}

}  // namespace
}  // namespace dem
