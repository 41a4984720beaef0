// Owns: the fast tier's spring law (contact.k_t > 0) against the scalar kernel's over 40 steps of a drifting dense
// packing (the normals turn, the springs grow, stick and slide): per grain, force and torque within 1e-12 of the
// grain's largest contact force at every step, and each shear displacement within kShearTol, at 1-3 threads.
// Not here: whole runs with the spring (test_history_kernels.cpp), the viscous fast tier (test_fast_tier.cpp).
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
#include "sim/simulation.hpp"
#include "support/dense_packing.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

constexpr double kFastRelTol = 1e-12;  // as test_fast_tier.cpp's, per grain and step
// Measured on these packings (the XML output's worst_force_and_shear_difference): forces 2.0e-13 of the grain's
// largest contact force (the spring's -(k_t xi + eta_t v_t) cancels more than the viscous law's 9e-15), shear
// displacements 3.4e-16 of the list's largest |xi|. A spring not projected, not rescaled at the cap or not zeroed
// is off by percents.
constexpr double kShearTol = 1e-13;
constexpr int kSteps = 40;
constexpr double kDt = 1e-3;  // [sqrt(d/g)] a drift of a few hundredths of d over the steps: the list stays valid

struct SpringRun {
  std::vector<ParticleArrays> forces;  // after each step
  std::vector<std::vector<PairContact>> logs;
  std::vector<double> shear_x, shear_y;
};

// Positions drift by x0 + s dt v (the same inputs for every kernel: no feedback), the springs evolve in the kernel.
SpringRun run_springs(const KernelInfo& k, const test::DensePacking& dp, const NeighborList& nl,
                      const ContactParams& cp, int threads) {
  SpringRun out{{}, {}, std::vector<double>(nl.neighbors.size(), 0.0), std::vector<double>(nl.neighbors.size(), 0.0)};
  KernelScratch scratch;
  ParticleArrays p = dp.p;
  for (int s = 0; s < kSteps; ++s) {
    for (std::size_t q = 0; q < p.size(); ++q) {
      p.x[q] = dp.p.x[q] + s * kDt * dp.p.vx[q];
      p.y[q] = dp.p.y[q] + s * kDt * dp.p.vy[q];
    }
    reset_forces(p, 1.0);
    std::vector<PairContact> log;
    k.fn(ContactLaw::kSpring)(p, nl, cp, PairState{out.shear_x.data(), out.shear_y.data(), kDt}, &log, threads,
                              scratch);
    out.forces.push_back(p);
    out.logs.push_back(std::move(log));
  }
  return out;
}

class FastSpring : public ::testing::TestWithParam<std::tuple<std::string, std::size_t, int>> {};

TEST_P(FastSpring, EachGrainAndSpringWithinItsBoundOfTheScalarKernel) {
  const auto [name, n, threads] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  ASSERT_EQ(k.tier, KernelTier::kFast);
  ASSERT_TRUE(k.contact_history());
  test::DensePacking dp = test::dense_packing(n, n <= 2000 ? 40 : 200, 14.0, 23 + n);  // the list build sorts it
  NeighborList nl;
  CellGrid grid;
  build_neighbor_list(dp.p, dp.g, 1.1, 0.2, nl, grid);
  SimConfig cfg;
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  const ContactParams cp = make_contact_params(cfg);
  const SpringRun ref = run_springs(test::kernel_named("scalar"), dp, nl, cp, 1);
  const SpringRun got = run_springs(k, dp, nl, cp, threads);

  std::size_t sliding = 0, sticking = 0, bad = 0;
  double worst = 0.0;
  for (int s = 0; s < kSteps; ++s) {
    const ParticleArrays &a = ref.forces[s], &b = got.forces[s];
    std::vector<double> scale(n, 0.0);
    for (const PairContact& e : ref.logs[s]) {
      const double f = std::hypot(e.fx, e.fy);
      scale[e.i] = std::max(scale[e.i], f);
      scale[e.j] = std::max(scale[e.j], f);
      // the reference's regime: |F_t| on the cone mu |F_n| (sliding) or inside it (sticking, F_t != 0)
      const double dx = a.x[e.i] - a.x[e.j], dy = a.y[e.i] - a.y[e.j], d = std::hypot(dx, dy);
      const double f_n = (e.fx * dx + e.fy * dy) / d;
      const double f_t = std::hypot(e.fx - f_n * dx / d, e.fy - f_n * dy / d), cap = cp.mu_p * std::fabs(f_n);
      sliding += f_t > 0.0 && std::fabs(f_t - cap) <= 1e-9 * cap;
      sticking += f_t > 0.0 && f_t < (1.0 - 1e-6) * cap;
    }
    ASSERT_EQ(ref.logs[s].size(), got.logs[s].size()) << "step " << s << ": a lost or extra contact";
    for (std::size_t i = 0; i < n; ++i) {
      const double d = std::max({std::fabs(a.fx[i] - b.fx[i]), std::fabs(a.fy[i] - b.fy[i]),
                                 std::fabs(a.torque[i] - b.torque[i]) / dp.p.radius[i]});
      ASSERT_TRUE(std::isfinite(d)) << "grain " << i << " step " << s;
      if (scale[i] == 0.0) continue;
      worst = std::max(worst, d / scale[i]);
      if (d > kFastRelTol * scale[i] && ++bad <= 10)
        ADD_FAILURE() << name << " step " << s << " grain " << i << ": F = (" << b.fx[i] << ", " << b.fy[i]
                      << "); scalar (" << a.fx[i] << ", " << a.fy[i] << "), largest contact " << scale[i];
    }
  }
  EXPECT_GT(sliding, ref.logs.back().size()) << "sliding contacts (the cap and rescale) must be exercised";
  EXPECT_GT(sticking, ref.logs.back().size()) << "sticking contacts (the spring itself) must be exercised";

  double xi_max = 0.0, shear_worst = 0.0;
  for (std::size_t e = 0; e < ref.shear_x.size(); ++e)
    xi_max = std::max(xi_max, std::hypot(ref.shear_x[e], ref.shear_y[e]));
  ASSERT_GT(xi_max, 0.0);
  for (std::size_t e = 0; e < ref.shear_x.size(); ++e)
    shear_worst = std::max({shear_worst, std::fabs(ref.shear_x[e] - got.shear_x[e]) / xi_max,
                            std::fabs(ref.shear_y[e] - got.shear_y[e]) / xi_max});
  char text[64];
  std::snprintf(text, sizeof text, "%.3g / %.3g", worst, shear_worst);
  RecordProperty("worst_force_and_shear_difference", text);
  EXPECT_LE(shear_worst, kShearTol) << "shear displacements";
}

std::vector<std::tuple<std::string, std::size_t, int>> cases() {
  std::vector<std::tuple<std::string, std::size_t, int>> out;
  for (const auto& k : available_kernels())
    if (k.tier == KernelTier::kFast && k.contact_history()) {
      out.emplace_back(std::string(k.name), 2000, 1);
      for (int t : {1, 2, 3}) out.emplace_back(std::string(k.name), 20000, t);
    }
  for (const auto& k : test::emulated_kernels())  // SIMDe is slow: the small packing only
    if (k.tier == KernelTier::kFast && k.contact_history()) out.emplace_back(std::string(k.name), 2000, 1);
  return out;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FastSpring);
INSTANTIATE_TEST_SUITE_P(FastTier, FastSpring, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_n" + std::to_string(std::get<1>(info.param)) + "_t" +
         std::to_string(std::get<2>(info.param));
});

}  // namespace
}  // namespace dem
