// Owns: the kernels with contact history (contact.k_t > 0) against the scalar one: 200 steps of a pile at 1-3
// threads (a reference-tier kernel at one thread bitwise, springs included), and their selection: auto falls
// back to the first supported kernel with history, a named kernel without it is refused naming it and
// contact.k_t, `silodem kernels` says which have it.
// Not here: the law itself (tests/engine/test_tangential_spring.cpp), kernels without history
// (test_kernel_equivalence.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kernels/contact_kernel.hpp"
#include "sim/simulation.hpp"
#include "sim/state_hash.hpp"
#include "support/dense_packing.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

struct PileRun {
  ParticleArrays p;
  ContactHistoryState springs;
};

PileRun run_pile(const test::DensePacking& dp, const KernelInfo& k, int threads) {
  SimConfig cfg;
  cfg.silo_width = dp.g.width;
  cfg.silo_orifice_width = dp.g.orifice_width;
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  cfg.run_threads = threads;
  cfg.run_kernel = "scalar";
  Simulation sim(cfg, dp.p);
  sim.set_kernel(k);
  sim.open_orifice();
  for (int s = 0; s < 200; ++s) sim.step();
  return {sim.particles(), sim.contact_history()};
}

class HistoryKernels : public ::testing::TestWithParam<std::tuple<std::string, std::size_t, int>> {};

// Tolerances as test_kernel_equivalence.cpp's TwoHundredStepsStayWithScalar (reordered sums at > 1 thread):
// positions 1e-12 d, velocities 1e-10 sqrt(g d), the fast tier 100x that; a missed or doubled spring moves a grain
// by far more.
TEST_P(HistoryKernels, TwoHundredStepsStayWithScalar) {
  const auto& [name, n, threads] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  ASSERT_TRUE(k.contact_history());
  const test::DensePacking dp = test::dense_packing(n, n <= 2000 ? 40 : 200, 14.0, 7);
  const PileRun ref = run_pile(dp, test::kernel_named("scalar"), 1);
  const PileRun got = run_pile(dp, k, threads);
  ASSERT_GT(ref.springs.pairs.size(), n / 10) << "the pile must hold springs";
  if (threads == 1 && k.tier == KernelTier::kReference) {
    EXPECT_EQ(state_hash(ref.p), state_hash(got.p)) << "one thread of a reference-tier kernel is bitwise scalar";
    ASSERT_EQ(ref.springs.pairs.size(), got.springs.pairs.size());
    for (std::size_t s = 0; s < ref.springs.pairs.size(); ++s) {
      EXPECT_EQ(ref.springs.pairs[s].key, got.springs.pairs[s].key);
      EXPECT_EQ(ref.springs.pairs[s].x, got.springs.pairs[s].x);
      EXPECT_EQ(ref.springs.pairs[s].y, got.springs.pairs[s].y);
    }
  }
  std::vector<std::size_t> at(n);
  for (std::size_t q = 0; q < n; ++q) at[static_cast<std::size_t>(got.p.id[q])] = q;
  double dx = 0.0, dv = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t g = at[static_cast<std::size_t>(ref.p.id[q])];
    dx = std::max({dx, std::fabs(ref.p.x[q] - got.p.x[g]), std::fabs(ref.p.y[q] - got.p.y[g])});
    dv = std::max({dv, std::fabs(ref.p.vx[q] - got.p.vx[g]), std::fabs(ref.p.vy[q] - got.p.vy[g])});
  }
  // The fast tier rounds every contact otherwise, every step: test_kernel_equivalence.cpp's fast bounds (measured
  // with the spring, avx*_fast at N = 2e4: 1.6e-12 d and 2.7e-10 sqrt(g d), a margin of ~40 to them).
  const bool fast = k.tier == KernelTier::kFast;
  EXPECT_LE(dx, fast ? 1e-10 : 1e-12);
  EXPECT_LE(dv, fast ? 1e-8 : 1e-10);
}

std::vector<std::tuple<std::string, std::size_t, int>> cases() {
  std::vector<std::tuple<std::string, std::size_t, int>> out;
  for (const KernelInfo& k : available_kernels())
    if (k.contact_history() && k.name != "scalar")
      for (std::size_t n : {std::size_t{1000}, std::size_t{20000}})
        for (int t : {1, 2, 3}) out.emplace_back(std::string(k.name), n, t);
  return out;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(HistoryKernels);
INSTANTIATE_TEST_SUITE_P(WithHistory, HistoryKernels, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_n" + std::to_string(std::get<1>(info.param)) + "_t" +
         std::to_string(std::get<2>(info.param));
});

TEST(HistoryKernelSelection, AutoFallsBackToTheFirstSupportedKernelWithHistory) {
  ::unsetenv("DEM_KERNEL");
  const KernelInfo* first = nullptr;
  for (const KernelInfo& k : available_kernels())
    if (kernel_supported(k) && k.contact_history() && !first) first = &k;
  ASSERT_NE(first, nullptr) << "scalar has history";
  EXPECT_EQ(&select_kernel("auto", ContactLaw::kSpring), first);
  SimConfig cfg;
  cfg.contact_k_t = 1e5;
  EXPECT_EQ(&kernel_for(cfg), first);
  cfg.contact_k_t = 0.0;
  EXPECT_EQ(&kernel_for(cfg), &select_kernel("auto"));
}

TEST(HistoryKernelSelection, ANamedKernelWithoutHistoryIsRefused) {
  const KernelInfo* without = nullptr;
  for (const KernelInfo& k : available_kernels())
    if (kernel_supported(k) && !k.contact_history()) without = &k;
  if (!without) GTEST_SKIP() << "every kernel supported here has contact history";
  try {
    select_kernel(without->name, ContactLaw::kSpring);
    FAIL() << without->name << " was accepted for contact.k_t > 0";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(std::string(without->name)), std::string::npos) << m;
    EXPECT_NE(m.find("contact.k_t"), std::string::npos) << m;
    EXPECT_NE(m.find("scalar"), std::string::npos) << "names the kernels that have it: " << m;
  }
  EXPECT_NO_THROW(select_kernel(without->name, ContactLaw::kViscous));
  SimConfig cfg;
  cfg.contact_k_t = 1e5;
  cfg.run_kernel = std::string(without->name);
  EXPECT_THROW(Simulation{cfg}, std::invalid_argument);
  const auto out = test::fresh_dir("history_refused");
  const auto r = test::run_silodem("run " + test::source_path("configs/silo_tiny.toml") + " --out " + out.string() +
                                   " --set contact.k_t=1e5 --kernel " + std::string(without->name));
  EXPECT_EQ(r.status, 2) << "bad input" << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
  EXPECT_NE(r.output.find("contact.k_t"), std::string::npos) << r.output;
  std::filesystem::remove_all(out);
}

TEST(HistoryKernelSelection, KernelsCommandListsWhichHaveHistory) {
  const auto r = test::run_silodem("kernels");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("history"), std::string::npos) << r.output;
  for (const KernelInfo& k : available_kernels()) {
    const auto at = r.output.find("\n" + std::string(k.name) + " ");
    ASSERT_NE(at, std::string::npos) << k.name;
    const std::string line = r.output.substr(at + 1, r.output.find('\n', at + 1) - at - 1);
    const bool says_yes = line.find(k.contact_history() ? " yes " : " no ", 20) != std::string::npos;
    EXPECT_TRUE(says_yes) << line;
  }
}

TEST(HistoryKernelSelection, KernelsCommandKeepsItsColumnsAlignedForLongNames) {
  const auto r = test::run_silodem("kernels");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto header_end = r.output.find('\n');
  const std::size_t column = r.output.substr(0, header_end).find("supported");
  ASSERT_NE(column, std::string::npos) << r.output;
  for (const KernelInfo& k : available_kernels()) {
    const auto at = r.output.find("\n" + std::string(k.name) + " ");
    ASSERT_NE(at, std::string::npos) << k.name;
    const std::string line = r.output.substr(at + 1, r.output.find('\n', at + 1) - at - 1);
    EXPECT_EQ(line.find_first_not_of(' ', k.name.size()), column) << line;  // "yes"/"no" under "supported"
  }
}

}  // namespace
}  // namespace dem
