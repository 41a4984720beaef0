// Owns: the fast tier's bound against the scalar reference: per grain, force and torque within kFastRelTol of that
// grain's largest contact force (and per logged contact), at 1-3 threads, on dense packings at rest and moving.
// and the tiny silo's discharge rate against its reference kernel's. Not here: the checks every kernel shares
// (test_kernel_equivalence.cpp, test_kernel_selection.cpp), the 8 + 8 paper-size flow (bench/compare_tiers.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>

#include "core/config.hpp"
#include "engine/cell_list.hpp"
#include "engine/integrator.hpp"
#include "kernels/contact_kernel.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/dense_packing.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

// The fast force pass rounds otherwise than the reference (FMA, one reciprocal per normal, one division per
// F_t): a few ulp per contact, and its sums in the same order. Measured on these packings: the largest per-grain
// difference is 9.2e-15 of the grain's largest contact force (worst_relative_difference in the XML output).
// 1e-12 leaves a margin of ~100, while a contact on the wrong grain, lost, doubled or of the wrong sign moves a
// grain's force by the whole contact (relative 1). Checked by mutation: a flipped sign of (n x F_t)_z fails every
// moving case, avx512's row window read one grain off fails every avx512 moving case.
constexpr double kFastRelTol = 1e-12;

struct Case {
  test::DensePacking dp;
  NeighborList nl;
};

Case make_case(std::size_t n, uint64_t seed, double moving) {
  Case c{test::dense_packing(n, n <= 2000 ? 40 : 200, 14.0, seed, moving), {}};
  CellGrid grid;
  build_neighbor_list(c.dp.p, c.dp.g, 1.1, 0.2, c.nl, grid);
  return c;
}

struct Forces {
  ParticleArrays p;
  std::vector<PairContact> log;
};

Forces forces(const KernelInfo& k, const Case& c, int threads) {
  Forces f{c.dp.p, {}};
  KernelScratch scratch;
  reset_forces(f.p, 1.0);
  k.fn(ContactLaw::kViscous)(f.p, c.nl, make_contact_params(SimConfig{}), PairState{}, &f.log, threads, scratch);
  return f;
}

std::vector<std::string> fast_kernels() {
  std::vector<std::string> out;
  for (const auto& k : available_kernels())
    if (k.tier == KernelTier::kFast) out.emplace_back(k.name);
  for (const auto& k : test::emulated_kernels())
    if (k.tier == KernelTier::kFast) out.emplace_back(k.name);
  return out;
}

class FastTier : public ::testing::TestWithParam<std::tuple<std::string, std::size_t, int, double>> {};

TEST_P(FastTier, EachGrainWithinItsBoundOfTheScalarKernel) {
  const auto [name, n, threads, moving] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  ASSERT_EQ(k.tier, KernelTier::kFast);
  const Case c = make_case(n, 17 + n, moving);
  const Forces ref = forces(select_kernel("scalar"), c, 1);
  const Forces got = forces(k, c, threads);

  // each grain's largest contact force in the reference, the scale of its bound (the gravity term reset_forces
  // adds is exact in both and cancels)
  std::vector<double> scale(n, 0.0);
  std::size_t at_rest = 0;
  for (const PairContact& e : ref.log) {
    const double f = std::hypot(e.fx, e.fy);
    scale[e.i] = std::max(scale[e.i], f);
    scale[e.j] = std::max(scale[e.j], f);
    at_rest += c.dp.p.vx[e.i] == 0.0 && c.dp.p.vx[e.j] == 0.0 && c.dp.p.omega[e.i] == 0.0 && c.dp.p.omega[e.j] == 0.0;
  }
  EXPECT_GT(at_rest, 0u) << "contacts with v_t = 0 (F_t must be exactly 0 there, not NaN)";
  ASSERT_GT(ref.log.size(), n / 2) << "a dense packing";

  double worst = 0.0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::max({std::fabs(got.p.fx[i] - ref.p.fx[i]), std::fabs(got.p.fy[i] - ref.p.fy[i]),
                               std::fabs(got.p.torque[i] - ref.p.torque[i]) / c.dp.p.radius[i]});
    ASSERT_TRUE(std::isfinite(got.p.fx[i]) && std::isfinite(got.p.fy[i]) && std::isfinite(got.p.torque[i]))
        << "grain " << i;
    if (scale[i] == 0.0) {  // no contact: the kernel must not touch it
      EXPECT_EQ(d, 0.0) << "grain " << i << " has no contact";
      continue;
    }
    worst = std::max(worst, d / scale[i]);
    if (d > kFastRelTol * scale[i] && ++bad <= 10)
      ADD_FAILURE() << name << " grain " << i << ": F = (" << got.p.fx[i] << ", " << got.p.fy[i] << "), T = "
                    << got.p.torque[i] << "; scalar (" << ref.p.fx[i] << ", " << ref.p.fy[i] << "), "
                    << ref.p.torque[i] << "; largest contact " << scale[i];
  }
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3g", worst);
  RecordProperty("worst_relative_difference", worst_text);

  // every logged contact within the bound of its own grains' scale
  auto sorted = [](std::vector<PairContact> v) {
    std::sort(v.begin(), v.end(), [](const PairContact& a, const PairContact& b) {
      return std::tie(a.i, a.j) < std::tie(b.i, b.j);
    });
    return v;
  };
  const auto a = sorted(ref.log), b = sorted(got.log);
  ASSERT_EQ(a.size(), b.size()) << "a lost or extra contact";
  for (std::size_t q = 0; q < a.size(); ++q) {
    ASSERT_EQ(a[q].i, b[q].i);
    ASSERT_EQ(a[q].j, b[q].j);
    const double tol = kFastRelTol * std::max(scale[a[q].i], scale[a[q].j]);
    ASSERT_NEAR(a[q].fx, b[q].fx, tol) << "contact " << a[q].i << "-" << a[q].j;
    ASSERT_NEAR(a[q].fy, b[q].fy, tol) << "contact " << a[q].i << "-" << a[q].j;
  }
}

// Contacts of grains far apart in a short list: (0, 1) and (20, 21) only, fewer than one vector, so the force pass's
// one vector holds padding after them. Regression: avx512_fast read grain 20's i-side velocities and spin from a
// window at grain 0 (its padding rows, grain 0 then, hid that lane 1 lay outside the window): grain 4's, a force off
// by ~10 % (found by test_pruned_traversal.cpp's kind of comparison, avx512_fast against avx2_fast on a tiny fill).
TEST(FastTierSparse, ContactsOfDistantRowsInOneShortVector) {
  ParticleArrays p;
  constexpr int kGrains = 40;
  for (int k = 0; k < kGrains; ++k) p.add(2.0 * k, 1.0, 1.0, 1.0, k);  // 2 d apart: no contact
  p.x[1] = p.x[0] + 0.999;
  p.x[21] = p.x[20] + 0.999;
  p.y[21] += 0.01;
  for (int k = 0; k < kGrains; ++k) {
    p.vx[k] = 0.1 * (k % 7) - 0.3;
    p.vy[k] = 0.05 * (k % 5) - 0.1;
    p.omega[k] = 0.2 * (k % 3) - 0.2;
  }
  NeighborList nl;
  nl.offsets.assign(kGrains + 1, 0);
  for (int i = 0; i < kGrains; ++i) {
    if (i == 0 || i == 20) nl.neighbors.push_back(static_cast<uint32_t>(i + 1));
    nl.offsets[i + 1] = static_cast<uint32_t>(nl.neighbors.size());
  }
  const ContactParams cp = make_contact_params(SimConfig{});
  ParticleArrays ref = p;
  reset_forces(ref, 1.0);
  KernelScratch scalar_scratch;
  select_kernel("scalar").fn(ContactLaw::kViscous)(ref, nl, cp, PairState{}, nullptr, 1, scalar_scratch);
  ASSERT_NE(ref.fx[20], 0.0) << "grains 20 and 21 touch";
  double scale = 0.0;  // the largest contact force, the bound's scale as in the test above
  for (int i = 0; i < kGrains; ++i) scale = std::max(scale, std::hypot(ref.fx[i], ref.fy[i] + ref.mass[i]));
  for (const auto& name : fast_kernels()) {
    const KernelInfo& k = test::kernel_named(name);
    if (!kernel_supported(k)) continue;
    ParticleArrays got = p;
    reset_forces(got, 1.0);
    KernelScratch scratch;
    k.fn(ContactLaw::kViscous)(got, nl, cp, PairState{}, nullptr, 1, scratch);
    for (int i = 0; i < kGrains; ++i) {
      EXPECT_NEAR(got.fx[i], ref.fx[i], kFastRelTol * scale) << name << " grain " << i;
      EXPECT_NEAR(got.fy[i], ref.fy[i], kFastRelTol * scale) << name << " grain " << i;
      EXPECT_NEAR(got.torque[i], ref.torque[i], kFastRelTol * scale) << name << " grain " << i;
    }
  }
}

// avx512_fast and avx2_fast run the same law lane by lane (fast_force_pass.hpp) and sum in the same order, so they
// step bitwise alike: two ISAs' loads and windows checked against each other from a random fill of the tiny silo
// (grains falling, few contacts, then the pile forming), where the regression above showed at step 8663.
TEST(FastTierTwins, Avx512AndAvx2FastStepBitwiseAlike) {
  const KernelInfo& wide = test::kernel_named("avx512_fast");
  const KernelInfo& narrow = test::kernel_named("avx2_fast");
  if (!kernel_supported(wide) || !kernel_supported(narrow)) GTEST_SKIP() << "needs AVX-512 and AVX2";
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  cfg.run_kernel = "avx2_fast";
  Simulation a(cfg);
  Simulation b = a;
  b.set_kernel(wide);
  for (int s = 0; s < 12000; ++s) {
    a.step();
    b.step();
  }
  const ParticleArrays &pa = a.particles(), &pb = b.particles();
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pa.size(); ++i)
    differ += pa.x[i] != pb.x[i] || pa.y[i] != pb.y[i] || pa.vx[i] != pb.vx[i] || pa.vy[i] != pb.vy[i] ||
              pa.omega[i] != pb.omega[i] || pa.fx[i] != pb.fx[i] || pa.fy[i] != pb.fy[i];
  EXPECT_EQ(differ, 0u);
}

// The fast tier is not the reference: at least one grain's force differs in its last bits (else the test above
// would prove nothing about the rounding it tolerates, and the kernel would belong in the reference tier).
TEST_P(FastTier, RoundsOtherwiseThanTheReference) {
  const auto [name, n, threads, moving] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  if (threads != 1 || n != 1000 || moving == 0.0) GTEST_SKIP() << "one case is enough";
  const Case c = make_case(n, 17 + n, moving);
  const Forces ref = forces(select_kernel("scalar"), c, 1);
  const Forces got = forces(k, c, threads);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) differ += got.p.fx[i] != ref.p.fx[i] || got.p.fy[i] != ref.p.fy[i];
  EXPECT_GT(differ, 0u);
}

// The same flow, small: configs/silo_tiny.toml (N = 400, D = 8), six members, each filled once with the scalar
// kernel (its own fill protocol), then opened and run 10 000 steps (the first grains exit after ~2 time units)
// + 20 000 steps counted, once on the
// fast kernel and once on its reference-tier twin (the name up to its first "_"). The trajectories decorrelate within a
// few hundred steps, so the two sets of rates are two samples of one flow: their means must agree within 3
// combined standard errors (a chance failure of ~0.3 % for a correct kernel; the seeds are fixed, so the test
// gives the same answer every run). Measured: 24.7 +- 1.0 exits (both fast kernels give the same counts) against
// 24.8 +- 0.8; with grain-grain friction taken out of the fast pass, 30.5 +- 1.0: the test fails, as it should.
TEST(FastTierFlow, TinySiloDrainsAtTheReferenceRate) {
  int checked = 0;
  for (const KernelInfo& k : available_kernels()) {
    if (k.tier != KernelTier::kFast || !kernel_supported(k)) continue;
    if (k.name.ends_with("_pruned")) continue;  // bitwise its _fast twin's steps (test_pruned_traversal.cpp)
    ++checked;
    const std::string twin_name(k.name.substr(0, k.name.find('_')));  // avx512_fast, avx512_pruned -> avx512
    const KernelInfo& twin = test::kernel_named(twin_name);
    ASSERT_EQ(twin.tier, KernelTier::kReference) << twin_name;
    std::vector<double> rate[2];
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
      cfg.run_kernel = "scalar";
      cfg.run_seed = static_cast<int64_t>(seed);
      Simulation filled(cfg);
      settle_fill(filled, /*quiet=*/true);
      filled.open_orifice();
      for (int side = 0; side < 2; ++side) {
        Simulation sim = filled;
        sim.set_kernel(side == 0 ? twin : k);
        for (int s = 0; s < 10000; ++s) sim.step();
        const std::size_t before = sim.exits().size();
        for (int s = 0; s < 20000; ++s) sim.step();
        rate[side].push_back(static_cast<double>(sim.exits().size() - before));
      }
    }
    auto mean_se = [](const std::vector<double>& v) {
      double m = 0.0, q = 0.0;
      for (double x : v) m += x;
      m /= static_cast<double>(v.size());
      for (double x : v) q += (x - m) * (x - m);
      return std::pair{m, std::sqrt(q / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()))};
    };
    const auto [m_ref, se_ref] = mean_se(rate[0]);
    const auto [m_fast, se_fast] = mean_se(rate[1]);
    EXPECT_GT(m_ref, 10.0) << "the silo drains";
    EXPECT_GT(se_ref + se_fast, 0.0) << "the members differ";
    EXPECT_LE(std::fabs(m_fast - m_ref), 3.0 * std::hypot(se_ref, se_fast))
        << k.name << ": " << m_fast << " +- " << se_fast << " grains per 20 000 steps against " << twin_name << "'s "
        << m_ref << " +- " << se_ref;
    RecordProperty(std::string(k.name) + "_exits", std::to_string(m_fast) + " vs " + std::to_string(m_ref));
  }
  if (checked == 0) GTEST_SKIP() << "no fast-tier kernel runs on this CPU";
}

std::vector<std::tuple<std::string, std::size_t, int, double>> cases() {
  std::vector<std::tuple<std::string, std::size_t, int, double>> out;
  for (const auto& name : fast_kernels())
    // 1000: unforked; 12500: the threaded pipeline with spills at 2-3 threads. moving 0: every grain at rest
    // (v_t = 0 in every contact), 0.9: most grains moving.
    for (std::size_t n : {std::size_t{1000}, std::size_t{12500}})
      for (int t : {1, 2, 3})
        for (double moving : {0.0, 0.9}) out.emplace_back(name, n, t, moving);
  return out;
}

INSTANTIATE_TEST_SUITE_P(FastKernels, FastTier, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_N" + std::to_string(std::get<1>(info.param)) + "_T" +
         std::to_string(std::get<2>(info.param)) + (std::get<3>(info.param) == 0.0 ? "_rest" : "_moving");
});

}  // namespace
}  // namespace dem
