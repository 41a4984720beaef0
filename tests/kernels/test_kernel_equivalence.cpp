// Owns: every registered kernel checked against the scalar reference: forces, torques and the contact log on
// dense polydisperse packings (with exactly-touching contacts), 200 steps of a pile, at 1-3 threads and at
// sizes below and above the pair pipeline's and the integrator's fork thresholds (core/branch_stats.hpp
// proves which branch ran); the wall forces on the same packings against a brute-force oracle.
// Not here: selection and run-to-run determinism (test_kernel_selection.cpp), the force law against its
// closed form (test_contact_analytic.cpp, test_contact_model.cpp).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "core/branch_stats.hpp"
#include "engine/cell_list.hpp"
#include "kernels/contact_kernel.hpp"
#include "support/dense_packing.hpp"
#include "engine/integrator.hpp"
#include "sim/simulation.hpp"
#include "sim/state_hash.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

// The reference-tier kernels restate the reference's arithmetic in the same order without FMA, so each contact's
// force is bitwise the reference's; the fast tier's differs by a few ulp (test_fast_tier.cpp). Threads change only
// the order of the sums for grains whose contacts straddle a thread boundary: a few ulp of the largest terms, so
// 1e-12 relative to max |F| (and max |F| r_max for torques) leaves a margin of ~1e3, while a missed, doubled or
// wrong contact shifts a grain's force by at least the dashpot and spring of one contact, many orders above the
// tolerance.
constexpr double kForceRelTol = 1e-12;
constexpr double kRMax = 0.55;  // [d] largest radius of dense_packing()

// [pairs] the pair pipeline forks only above this many candidates per thread (kernels/pair_pipeline.cpp)
constexpr std::size_t kPipelinePairsPerThread = 8192;
// [grains] the integrator loops fork only above this many grains per thread (engine/integrator.cpp)
constexpr std::size_t kIntegratorGrainsPerThread = 4096;

struct ForceResult {
  ParticleArrays p;
  std::vector<PairContact> pairs;
};

ContactParams default_params() { return make_contact_params(SimConfig{}); }

// The kernel's grain-grain forces alone (walls are not the kernels' business: WallForces below).
ForceResult forces_with(const KernelInfo& k, const test::DensePacking& dp, const NeighborList& nl, int threads) {
  ForceResult r{dp.p, {}};
  const ContactParams cp = default_params();
  KernelScratch scratch;
  reset_forces(r.p, 1.0);
  k.fn(ContactLaw::kViscous)(r.p, nl, cp, PairState{}, &r.pairs, threads, scratch);
  return r;
}

// The threads the pair pipeline splits `pairs` candidates over when `threads` are available (1: serial).
int pipeline_threads(std::size_t pairs, int threads) {
  return static_cast<int>(std::clamp<std::size_t>(pairs / kPipelinePairsPerThread, 1, threads));
}

struct Built {
  test::DensePacking dp;
  NeighborList nl;
};

Built build(std::size_t n, uint64_t seed) {
  const int width = n <= 2000 ? 40 : 200;  // [d] keeps the packing ~25 (1e3) and ~500 (1e5) rows tall
  Built b{test::dense_packing(n, width, 14.0, seed), {}};
  CellGrid grid;
  build_neighbor_list(b.dp.p, b.dp.g, 1.1, 0.2, b.nl, grid);
  return b;
}

class KernelEquivalence : public ::testing::TestWithParam<std::tuple<std::string, std::size_t, int>> {
 protected:
  const KernelInfo& kernel() { return test::kernel_named(std::get<0>(GetParam())); }
};

TEST_P(KernelEquivalence, ForcesTorquesAndLogMatchScalar) {
  const KernelInfo& k = kernel();
  if (!kernel_supported(k)) GTEST_SKIP() << k.name << " is not supported on this CPU";
  const std::size_t n = std::get<1>(GetParam());
  const int threads = std::get<2>(GetParam());
  const Built b = build(n, 42 + n);
  const ForceResult ref = forces_with(select_kernel("scalar"), b.dp, b.nl, 1);
  branch_stats::reset();
  const ForceResult got = forces_with(k, b.dp, b.nl, threads);

  // The branch the test claims to cover ran: the threaded pipeline (with cross-thread spills) exactly when
  // the candidates exceed its threshold, with the thread count it should use; never for the scalar loop.
  const auto forked = branch_stats::get(branch_stats::Branch::kPairsThreaded);
  const int expect_threads = k.name == "scalar" ? 1 : pipeline_threads(b.nl.neighbors.size(), threads);
  if (expect_threads > 1) {
    EXPECT_EQ(forked.runs, 1u) << "the threaded pair pipeline did not run";
    EXPECT_EQ(forked.max_threads, expect_threads);
    EXPECT_GT(branch_stats::get(branch_stats::Branch::kPairSpills).runs, 0u) << "no contact crossed threads";
  } else {
    EXPECT_EQ(forked.runs, 0u) << b.nl.neighbors.size() << " candidates must not fork";
  }

  // the packing really has what the test claims to cover
  std::size_t exact = 0;
  for (std::size_t i = 0; i < b.dp.p.size(); ++i)
    for (uint32_t q = b.nl.offsets[i]; q < b.nl.offsets[i + 1]; ++q) {
      const uint32_t j = b.nl.neighbors[q];
      const double dx = b.dp.p.x[i] - b.dp.p.x[j], dy = b.dp.p.y[i] - b.dp.p.y[j];
      const double rs = b.dp.p.radius[i] + b.dp.p.radius[j];
      exact += dx * dx + dy * dy == rs * rs;
    }
  EXPECT_GT(exact, 10u) << "pairs exactly at contact";
  EXPECT_GT(ref.pairs.size(), n / 2) << "a dense packing";

  double f_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) f_max = std::max({f_max, std::fabs(ref.p.fx[i]), std::fabs(ref.p.fy[i])});
  const double tol_f = kForceRelTol * f_max, tol_t = kForceRelTol * f_max * kRMax;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n && bad < 10; ++i) {
    const bool ok = std::fabs(got.p.fx[i] - ref.p.fx[i]) <= tol_f && std::fabs(got.p.fy[i] - ref.p.fy[i]) <= tol_f &&
                    std::fabs(got.p.torque[i] - ref.p.torque[i]) <= tol_t;
    if (!ok) {
      ++bad;
      ADD_FAILURE() << k.name << " grain " << i << ": F = (" << got.p.fx[i] << ", " << got.p.fy[i] << "), T = "
                    << got.p.torque[i] << "; scalar (" << ref.p.fx[i] << ", " << ref.p.fy[i] << "), "
                    << ref.p.torque[i] << "; max |F| = " << f_max;
    }
  }

  // contact log: the same set of pairs (each once, i < j in memory order), the same forces
  auto sorted = [](std::vector<PairContact> v) {
    std::sort(v.begin(), v.end(), [](const PairContact& a, const PairContact& c) {
      return std::tie(a.i, a.j) < std::tie(c.i, c.j);
    });
    return v;
  };
  const auto a = sorted(ref.pairs), c = sorted(got.pairs);
  ASSERT_EQ(a.size(), c.size());
  for (std::size_t q = 0; q < a.size(); ++q) {
    ASSERT_EQ(a[q].i, c[q].i);
    ASSERT_EQ(a[q].j, c[q].j);
    ASSERT_NEAR(a[q].fx, c[q].fx, tol_f);
    ASSERT_NEAR(a[q].fy, c[q].fy, tol_f);
  }

  // Unforked, every reference-tier kernel adds the reference's terms in the reference's order: the same bits,
  // grain by grain (the fast tier rounds otherwise: test_fast_tier.cpp holds it to its per-grain bound).
  if (expect_threads == 1 && k.tier == KernelTier::kReference) {
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; ++i)
      differ += got.p.fx[i] != ref.p.fx[i] || got.p.fy[i] != ref.p.fy[i] || got.p.torque[i] != ref.p.torque[i];
    EXPECT_EQ(differ, 0u) << k.name << ": grains whose force or torque is not bitwise the reference's";
    for (std::size_t q = 0; q < a.size(); ++q)
      ASSERT_TRUE(a[q].fx == c[q].fx && a[q].fy == c[q].fy) << k.name << ": logged contact " << q << " differs";
  }
}

// A kernel's scratch outlives its calls (the Simulation keeps one): whatever it keeps per list entry must
// follow a changed contact law on the same list (the fill schedule changes it between steps) and a rebuilt
// list. One scratch for three calls, each against a fresh scalar reference: the default law; beta_p and k_n
// changed; then the packing moved and its list rebuilt (the next build number), with the law changed back.
TEST_P(KernelEquivalence, KeptScratchFollowsTheContactLawAndTheList) {
  const KernelInfo& k = kernel();
  if (!kernel_supported(k)) GTEST_SKIP() << k.name << " is not supported on this CPU";
  const std::size_t n = std::get<1>(GetParam());
  if (n > 12500) GTEST_SKIP() << "the smaller packings cover it";
  const int threads = std::get<2>(GetParam());
  Built b = build(n, 5 + n);
  KernelScratch kept;
  ContactParams changed = default_params();
  changed.beta_p *= 0.5;
  changed.k_n *= 2.0;
  auto check = [&](const ContactParams& cp, const char* what) {
    ParticleArrays got = b.dp.p, want = b.dp.p;
    reset_forces(got, 1.0);
    reset_forces(want, 1.0);
    KernelScratch fresh;
    select_kernel("scalar").fn(ContactLaw::kViscous)(want, b.nl, cp, PairState{}, nullptr, 1, fresh);
    k.fn(ContactLaw::kViscous)(got, b.nl, cp, PairState{}, nullptr, threads, kept);
    double f_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) f_max = std::max({f_max, std::fabs(want.fx[i]), std::fabs(want.fy[i])});
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_NEAR(got.fx[i], want.fx[i], kForceRelTol * f_max) << what << ": grain " << i;
      ASSERT_NEAR(got.fy[i], want.fy[i], kForceRelTol * f_max) << what << ": grain " << i;
      ASSERT_NEAR(got.torque[i], want.torque[i], kForceRelTol * f_max * kRMax) << what << ": grain " << i;
    }
  };
  check(default_params(), "default law");
  check(changed, "beta_p and k_n changed, same list");
  for (std::size_t i = 0; i < n; ++i) b.dp.p.y[i] -= 0.01 * static_cast<double>(i % 3);  // squeeze some pairs
  CellGrid grid;
  const int64_t builds = b.nl.builds;
  build_neighbor_list(b.dp.p, b.dp.g, 1.1, 0.2, b.nl, grid);
  ASSERT_EQ(b.nl.builds, builds + 1);
  check(default_params(), "list rebuilt after a move");
}

// KernelScratch's copies are real (issue 18 item 5): a copied and an assigned Simulation carry the original's
// scratch and step exactly as the original does, and the original is untouched by them.
TEST(KernelScratchCopies, CopiedAndAssignedSimulationsStepAsTheOriginal) {
  const test::DensePacking dp = test::dense_packing(600, 20, 6.0, 11);
  SimConfig cfg;
  cfg.silo_width = dp.g.width;
  cfg.silo_orifice_width = dp.g.orifice_width;
  cfg.run_kernel = "compact";
  Simulation original(cfg, dp.p);
  original.open_orifice();
  for (int s = 0; s < 20; ++s) original.step();  // the scratch holds a damping cache for original's list
  Simulation copied = original;
  Simulation assigned(cfg, dp.p);
  assigned.step();
  assigned = original;
  for (int s = 0; s < 30; ++s) {
    original.step();
    copied.step();
    assigned.step();
  }
  EXPECT_EQ(state_hash(copied.particles()), state_hash(original.particles()));
  EXPECT_EQ(state_hash(assigned.particles()), state_hash(original.particles()));
}

// 200 steps (0.02 time units, ~10 collision times) of a dense pile under gravity from the same state. One
// thread: every sum in the reference's order, so the run must be bitwise the reference's. More threads: the
// reordered sums differ by ~1e-16 relative and contact chaos amplifies that; measured (avx512, T = 3, 1e5
// packing): positions within 1e-15 d, velocities within 1.3e-13 sqrt(g d). The bounds 1e-12 d and 1e-10
// sqrt(g d) allow for more amplification, yet a missed contact would move a grain's v by ~1e-2 per step.
TEST_P(KernelEquivalence, TwoHundredStepsStayWithScalar) {
  const KernelInfo& k = kernel();
  if (!kernel_supported(k)) GTEST_SKIP() << k.name << " is not supported on this CPU";
  const std::size_t n = std::get<1>(GetParam());
  const int threads = std::get<2>(GetParam());
  const test::DensePacking dp = test::dense_packing(n, n <= 2000 ? 40 : 200, 14.0, 7);
  auto run = [&](std::string_view name, int t) {
    SimConfig cfg;
    cfg.silo_width = dp.g.width;
    cfg.silo_orifice_width = dp.g.orifice_width;
    cfg.run_threads = t;
    Simulation sim(cfg, dp.p);
    sim.set_kernel(test::kernel_named(name));
    sim.open_orifice();
    for (int s = 0; s < 200; ++s) sim.step();
    return sim.particles();
  };
  const ParticleArrays ref = run("scalar", 1);
  branch_stats::reset();
  const ParticleArrays got = run(k.name, threads);
  // Both integrator loops forked exactly when the grains exceed their threshold, with that many threads.
  const int loop_threads = static_cast<int>(std::clamp<std::size_t>(n / kIntegratorGrainsPerThread, 1, threads));
  for (auto b : {branch_stats::Branch::kDriftThreaded, branch_stats::Branch::kKickThreaded}) {
    const auto c = branch_stats::get(b);
    if (loop_threads > 1) {
      EXPECT_EQ(c.runs, 200u) << branch_stats::name(b);
      EXPECT_EQ(c.max_threads, loop_threads) << branch_stats::name(b);
    } else {
      EXPECT_EQ(c.runs, 0u) << branch_stats::name(b) << " must not fork for " << n << " grains";
    }
  }
  if (threads == 1 && k.tier == KernelTier::kReference)
    EXPECT_EQ(state_hash(ref), state_hash(got)) << "one thread of a reference-tier kernel must be bitwise the reference";
  std::vector<std::size_t> at(n);
  for (std::size_t q = 0; q < n; ++q) at[static_cast<std::size_t>(got.id[q])] = q;
  double dx_max = 0.0, dv_max = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t g = at[static_cast<std::size_t>(ref.id[q])];
    dx_max = std::max({dx_max, std::fabs(ref.x[q] - got.x[g]), std::fabs(ref.y[q] - got.y[g])});
    dv_max = std::max({dv_max, std::fabs(ref.vx[q] - got.vx[g]), std::fabs(ref.vy[q] - got.vy[g])});
  }
  // The fast tier rounds every contact otherwise, every step, and chaos amplifies that further; measured (1e5
  // packing, every fast kernel and thread count): positions within 1.7e-12 d, velocities within 4.7e-10 sqrt(g d).
  // Its bounds, 1e-10 d and 1e-8 sqrt(g d), keep a margin of ~20-60 and stay far below a missed contact's 1e-2.
  const bool fast = k.tier == KernelTier::kFast;
  EXPECT_LE(dx_max, fast ? 1e-10 : 1e-12);
  EXPECT_LE(dv_max, fast ? 1e-8 : 1e-10);
}

// Walls are added by add_wall_forces for every kernel alike. Oracle: every grain against every wall element
// of the model by brute force (two side walls, the base outside the opening, the two edges as points), each
// contact through contact_force with the wall as an immovable grain of zero radius; the dense packings have
// all four kinds. Same law, same order of additions: equal to 1e-12 of max |F| (kForceRelTol's reasoning).
TEST(WallForces, DensePackingMatchesABruteForceOracle) {
  for (std::size_t n : {std::size_t{1000}, std::size_t{12500}}) {
    const Built b = build(n, 42 + n);
    const ContactParams cp = default_params();
    ParticleArrays got = b.dp.p;
    reset_forces(got, 0.0);
    std::vector<WallContact> log;
    add_wall_forces(got, b.nl.wall_candidates, b.dp.g, cp, WallState{}, &log);

    ParticleArrays want = b.dp.p;
    reset_forces(want, 0.0);
    const double hw = 0.5 * b.dp.g.width, ho = 0.5 * b.dp.g.orifice_width;
    std::size_t side = 0, base = 0, edge = 0;
    auto touch = [&](std::size_t i, double px, double py) {  // contact with the wall point (px, py)
      const double dx = want.x[i] - px, dy = want.y[i] - py, dist = std::sqrt(dx * dx + dy * dy);
      const double r = want.radius[i];
      const ContactForce f = contact_force(r - dist, dx / dist, dy / dist, want.vx[i], want.vy[i],
                                           want.omega[i] * r, want.mass[i], cp.beta_w, cp.mu_w, cp);
      want.fx[i] += f.fx;
      want.fy[i] += f.fy;
      want.torque[i] += -r * f.t_cross;
    };
    for (std::size_t i = 0; i < n; ++i) {
      const double x = want.x[i], y = want.y[i], r = want.radius[i];
      if (x - r < -hw) ++side, touch(i, -hw, y);  // nearest point of each wall element
      if (x + r > hw) ++side, touch(i, hw, y);
      if (std::fabs(y) < r && std::fabs(x) >= ho) ++base, touch(i, x, 0.0);
      for (double ex : {-ho, ho})
        if (std::fabs(x) < ho && std::hypot(x - ex, y) < r) ++edge, touch(i, ex, 0.0);
    }
    EXPECT_GT(side, 2u) << "side-wall contacts";
    EXPECT_GT(base, 10u) << "base contacts";
    EXPECT_GT(edge, 0u) << "orifice-edge contacts";
    EXPECT_EQ(log.size(), side + base + edge) << "the contact log lists every wall contact once";
    double f_max = 0.0;
    for (std::size_t i = 0; i < n; ++i) f_max = std::max({f_max, std::fabs(want.fx[i]), std::fabs(want.fy[i])});
    const double tol_f = kForceRelTol * f_max, tol_t = tol_f * kRMax;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_NEAR(got.fx[i], want.fx[i], tol_f) << "grain " << i;
      ASSERT_NEAR(got.fy[i], want.fy[i], tol_f) << "grain " << i;
      ASSERT_NEAR(got.torque[i], want.torque[i], tol_t) << "grain " << i;
    }
  }
}

std::vector<std::tuple<std::string, std::size_t, int>> cases() {
  std::vector<std::tuple<std::string, std::size_t, int>> out;
  std::vector<std::string> names;
  for (const auto& k : available_kernels()) names.emplace_back(k.name);
  for (const auto& k : test::emulated_kernels()) names.emplace_back(k.name);  // the avx512 source on any CPU
  for (const auto& name : names)
    // 1000: below every fork threshold; 12500: every threaded branch at 3 threads (the sanitizer builds run
    // it); 100000: the pipeline's many blocks per thread.
    for (std::size_t n : {std::size_t{1000}, std::size_t{12500}, std::size_t{100000}})
      for (int t : {1, 2, 3}) out.emplace_back(name, n, t);
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, KernelEquivalence, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_N" + std::to_string(std::get<1>(info.param)) + "_T" +
         std::to_string(std::get<2>(info.param));
});

}  // namespace
}  // namespace dem
