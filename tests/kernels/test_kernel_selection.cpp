// Owns: that DEM_KERNEL, run.kernel and --kernel select (and run) the named kernel, and that a run is bitwise
// reproducible for a given kernel, thread count and seed. Not here: agreement between kernels (test_kernel_equivalence.cpp).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "kernels/contact_kernel.hpp"
#include "support/dense_packing.hpp"
#include "sim/simulation.hpp"
#include "sim/state_hash.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

struct EnvKernel {  // sets DEM_KERNEL for one scope
  explicit EnvKernel(const std::string& v) { ::setenv("DEM_KERNEL", v.c_str(), 1); }
  ~EnvKernel() { ::unsetenv("DEM_KERNEL"); }
};

class KernelSelection : public ::testing::TestWithParam<std::string> {
 protected:
  const KernelInfo& kernel() { return test::kernel_named(GetParam()); }
};

TEST_P(KernelSelection, EnvConfigAndCliSelectIt) {
  const KernelInfo& k = kernel();
  if (!kernel_supported(k)) {
    EXPECT_THROW(select_kernel(k.name), std::invalid_argument);
    GTEST_SKIP() << k.name << " is not supported on this CPU";
  }
  const std::string name(k.name);
  EXPECT_EQ(&select_kernel(name), &k);
  {
    EnvKernel env(name);
    EXPECT_EQ(&select_kernel("auto"), &k) << "DEM_KERNEL decides auto";
    EXPECT_EQ(&select_kernel(""), &k);
  }
  // the Simulation holds and calls that kernel's function
  SimConfig cfg = test::free_space_config();
  cfg.run_kernel = name;
  Simulation sim(cfg, test::dense_packing(200, 20, 0.0, 3).p);
  EXPECT_EQ(sim.kernel().fn(ContactLaw::kViscous), k.fn(ContactLaw::kViscous));
  EXPECT_EQ(sim.kernel().name, k.name);

  // and so does the CLI, both ways, and says so in summary.json
  const std::string quick = " --set fill.ke_threshold=1e6 --set fill.min_steps=1000 --set fill.check_every=1000"
                            " --set run.transient_steps=200 --set run.steps=200";
  for (const bool by_env : {false, true}) {
    const auto dir = test::fresh_dir("select_" + name + (by_env ? "_env" : "_flag"));
    const std::string cmd = (by_env ? "" : " --kernel " + name) + std::string(" --out ") + dir.string() + quick;
    EnvKernel env(by_env ? name : std::string("scalar"));  // the flag must win over a different DEM_KERNEL
    const auto r = test::run_silodem("run " + test::source_path("configs/silo_tiny.toml") + cmd);
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream in(dir / "summary.json");
    const auto summary = nlohmann::json::parse(in);
    EXPECT_EQ(summary.at("kernel").get<std::string>(), name) << (by_env ? "DEM_KERNEL" : "--kernel");
    std::filesystem::remove_all(dir);
  }
}

TEST(KernelSelectionErrors, UnknownNameIsRefusedWithTheKnownOnes) {
  try {
    select_kernel("avx9000");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scalar"), std::string::npos) << e.what();
  }
}

TEST(KernelSelectionErrors, AutoPicksTheFirstSupportedRow) {
  const KernelInfo* first = nullptr;
  for (const auto& k : available_kernels())
    if (!first && kernel_supported(k)) first = &k;
  ::unsetenv("DEM_KERNEL");
  EXPECT_EQ(&select_kernel("auto"), first);
}

// configs/silo_tiny.toml, shortened: fill 3000 steps, open, 2000 steps of discharge (exits, re-insertion,
// rebuilds all happen). Its 400 grains stay below the threading thresholds, so the packing run below
// (1e5 grains, ~3e5 candidate pairs) is what exercises the threaded kernel and integrator.
uint64_t tiny_silo_hash(const std::string& kernel, int threads) {
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  Simulation sim(cfg);
  for (int s = 0; s < 3000; ++s) sim.step();
  sim.open_orifice();
  for (int s = 0; s < 2000; ++s) sim.step();
  return state_hash(sim.particles());
}

uint64_t packing_hash(const std::string& kernel, int threads) {
  const test::DensePacking dp = test::dense_packing(100000, 200, 14.0, 11);
  SimConfig cfg;
  cfg.silo_width = dp.g.width;
  cfg.silo_orifice_width = dp.g.orifice_width;
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  Simulation sim(cfg, dp.p);
  sim.open_orifice();
  for (int s = 0; s < 20; ++s) sim.step();
  return state_hash(sim.particles());
}

TEST_P(KernelSelection, SameKernelThreadsAndSeedGiveTheSameStateHash) {
  const KernelInfo& k = kernel();
  if (!kernel_supported(k)) GTEST_SKIP() << k.name << " is not supported on this CPU";
  const std::string name(k.name);
  for (int t : {1, 2, 3}) {
    EXPECT_EQ(tiny_silo_hash(name, t), tiny_silo_hash(name, t)) << name << " silo_tiny, threads " << t;
    EXPECT_EQ(packing_hash(name, t), packing_hash(name, t)) << name << " 1e5 packing, threads " << t;
  }
}

std::vector<std::string> kernel_names() {
  std::vector<std::string> out;
  for (const auto& k : available_kernels()) out.emplace_back(k.name);
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, KernelSelection, ::testing::ValuesIn(kernel_names()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace dem
