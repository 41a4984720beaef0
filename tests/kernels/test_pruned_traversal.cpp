// Owns: the pruned traversal's oracle (kernels/inner_list.hpp): every *_pruned kernel is bitwise its unpruned twin
// (*_fast: the same stages over the whole outer list) while the grains move and the inner list is pruned again, and
// over a flowing silo with exits and list rebuilds, at 1-3 threads, with the viscous law and with the tangential
// spring (k_t = 2/7 k_n: the springs bitwise too). A missed or extra contact, or a stale spring, changes the bits.
// Not here: the per-grain bound against the scalar kernel (test_fast_tier.cpp takes every fast row), resumes
// (tests/run's BitwiseResume takes every registered kernel).
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "core/config.hpp"
#include "engine/cell_list.hpp"
#include "engine/integrator.hpp"
#include "kernels/contact_kernel.hpp"
#include "kernels/inner_list.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/dense_packing.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

std::vector<std::string> pruned_kernels() {
  std::vector<std::string> out;
  for (const auto& k : available_kernels())
    if (std::string_view(k.name).ends_with("_pruned")) out.emplace_back(k.name);
  return out;
}

const KernelInfo& twin_of(const KernelInfo& k) {  // avx512_pruned -> avx512_fast
  const std::string_view name = k.name;
  return test::kernel_named(std::string(name.substr(0, name.size() - std::string_view("_pruned").size())) + "_fast");
}

void expect_same_forces(const ParticleArrays& a, const ParticleArrays& b, const std::string& where) {
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    differ += a.fx[i] != b.fx[i] || a.fy[i] != b.fy[i] || a.torque[i] != b.torque[i];
  EXPECT_EQ(differ, 0u) << where;
}

// A case: the pruned kernel, the thread count, and whether the law is the spring (k_t = 2/7 k_n) or the viscous one.
class PrunedTraversal : public ::testing::TestWithParam<std::tuple<std::string, int, bool>> {};

SimConfig law_config(bool spring) {
  SimConfig cfg;
  if (spring) cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  return cfg;
}

// One kernel's springs by outer list entry (empty for the viscous law), kept across the steps as a run keeps them.
struct Springs {
  std::vector<double> x, y;
  Springs(bool spring, std::size_t entries) : x(spring ? entries : 0, 0.0), y(spring ? entries : 0, 0.0) {}
  PairState state(double dt) { return x.empty() ? PairState{} : PairState{x.data(), y.data(), dt}; }
};

// A dense packing whose grains drift with their random velocities (0.9 of them moving, up to 1.4 sqrt(g d)) by up
// to 0.002 d a step for 45 steps: 0.09 d in all, inside the outer list's skin/2 = 0.1 (the list stays valid, as the
// test asserts), 3.6 gaps of the inner list, so it is pruned again several times while hundreds of contacts form
// and open. Each step both kernels evaluate the forces, each with its own kept scratch (and springs).
TEST_P(PrunedTraversal, BitwiseItsTwinWhileTheGrainsMove) {
  const auto [name, threads, spring] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  const KernelInfo& twin = twin_of(k);
  test::DensePacking dp = test::dense_packing(12500, 200, 14.0, 5, 0.9);
  NeighborList nl;
  CellGrid grid;
  build_neighbor_list(dp.p, dp.g, 1.1, 0.2, nl, grid);
  const ContactParams cp = make_contact_params(law_config(spring));
  const ContactLaw law = spring ? ContactLaw::kSpring : ContactLaw::kViscous;
  KernelScratch kept, kept_twin;
  constexpr double kDt = 0.002 / 1.42;  // [sqrt(d/g)] the fastest grain moves 0.002 d a step
  Springs springs(spring, nl.neighbors.size()), springs_twin(spring, nl.neighbors.size());
  std::size_t first_contacts = 0, changed = 0, loaded = 0;
  std::vector<PairContact> log, log_twin;
  for (int s = 0; s < 45; ++s) {
    ASSERT_FALSE(nl.needs_rebuild(dp.p)) << "step " << s << ": the outer list must stay valid";
    ParticleArrays a = dp.p, b = dp.p;
    reset_forces(a, 1.0);
    reset_forces(b, 1.0);
    log.clear();
    log_twin.clear();
    k.fn(law)(a, nl, cp, springs.state(kDt), &log, threads, kept);
    twin.fn(law)(b, nl, cp, springs_twin.state(kDt), &log_twin, threads, kept_twin);
    expect_same_forces(a, b, name + " step " + std::to_string(s));
    std::size_t springs_differ = 0;
    for (std::size_t e = 0; e < springs.x.size(); ++e) {
      springs_differ += springs.x[e] != springs_twin.x[e] || springs.y[e] != springs_twin.y[e];
      loaded += springs.x[e] != 0.0;
    }
    EXPECT_EQ(springs_differ, 0u) << name << " step " << s << ": springs by outer entry";
    ASSERT_EQ(log.size(), log_twin.size()) << "step " << s;
    for (std::size_t c = 0; c < log.size(); ++c) {
      ASSERT_EQ(log[c].i, log_twin[c].i) << "step " << s;
      ASSERT_EQ(log[c].j, log_twin[c].j) << "step " << s;
    }
    if (s == 0) first_contacts = log.size();
    changed = std::max(changed, log.size() > first_contacts ? log.size() - first_contacts : first_contacts - log.size());
    for (std::size_t i = 0; i < dp.p.size(); ++i) {
      dp.p.x[i] += kDt * dp.p.vx[i];
      dp.p.y[i] += kDt * dp.p.vy[i];
    }
  }
  EXPECT_GE(kernels::inner_list_prunes(kept), 4) << "the inner list was pruned again as the grains moved";
  EXPECT_GT(changed, 100u) << "contacts formed or opened while the grains moved";
  if (spring) EXPECT_GT(loaded, 1000u) << "springs were loaded";
}

// The whole step on a draining silo (configs/silo_tiny.toml, its fill by the scalar kernel): 26 000 steps with exits,
// re-insertions and list rebuilds on the pruned kernel and on its twin, from one state: every array bitwise equal.
// (Its ~1200 candidates never fork the pipeline: one thread count is enough.)
TEST_P(PrunedTraversal, BitwiseItsTwinOverAFlowingSilo) {
  const auto [name, threads, spring] = GetParam();
  const KernelInfo& k = test::kernel_named(name);
  if (!kernel_supported(k)) GTEST_SKIP() << name << " is not supported on this CPU";
  if (threads != 1) GTEST_SKIP() << "the tiny silo runs on one thread";
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  cfg.run_kernel = "scalar";
  cfg.run_threads = threads;
  if (spring) cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  Simulation filled(cfg);
  settle_fill(filled, /*quiet=*/true);
  filled.open_orifice();
  Simulation a = filled, b = filled;
  a.set_kernel(k);
  b.set_kernel(twin_of(k));
  const int64_t builds0 = a.neighbor_list().builds;
  for (int s = 0; s < 26000; ++s) {
    a.step();
    b.step();
  }
  EXPECT_GT(a.exits().size(), 0u) << "grains left and were re-inserted";
  EXPECT_EQ(a.exits().size(), b.exits().size());
  EXPECT_GT(a.neighbor_list().builds, builds0 + 5) << "the outer list was rebuilt";
  const ParticleArrays &pa = a.particles(), &pb = b.particles();
  ASSERT_EQ(pa.size(), pb.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pa.size(); ++i)
    differ += pa.x[i] != pb.x[i] || pa.y[i] != pb.y[i] || pa.vx[i] != pb.vx[i] || pa.vy[i] != pb.vy[i] ||
              pa.omega[i] != pb.omega[i];
  EXPECT_EQ(differ, 0u);
  expect_same_forces(pa, pb, name + " after 26000 steps");
  const ContactHistoryState ha = a.contact_history(), hb = b.contact_history();
  ASSERT_EQ(ha.pairs.size(), hb.pairs.size());
  if (spring) EXPECT_GT(ha.pairs.size(), 50u) << "the springs left in the drained silo (94 here)";
  std::size_t springs_differ = 0;
  for (std::size_t e = 0; e < ha.pairs.size(); ++e)
    springs_differ += ha.pairs[e].key != hb.pairs[e].key || ha.pairs[e].x != hb.pairs[e].x || ha.pairs[e].y != hb.pairs[e].y;
  EXPECT_EQ(springs_differ, 0u);
}

std::vector<std::tuple<std::string, int, bool>> cases() {
  std::vector<std::tuple<std::string, int, bool>> out;
  for (const auto& name : pruned_kernels())
    for (bool spring : {false, true})
      for (int t : {1, 2, 3}) out.emplace_back(name, t, spring);
  return out;
}

INSTANTIATE_TEST_SUITE_P(PrunedKernels, PrunedTraversal, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_T" + std::to_string(std::get<1>(info.param)) +
         (std::get<2>(info.param) ? "_spring" : "");
});

}  // namespace
}  // namespace dem
