// Owns: bitwise resume on a silo large enough that every threaded branch runs (the pair pipeline's fork and
// its cross-thread spills, both integrator loops), at 2 and 3 threads for every kernel, with the counters of
// core/branch_stats.hpp proving in the test that those branches ran with that many threads.
// Not here: the small-silo resume chain through every phase (test_checkpoint.cpp), force equivalence.
//
// The run starts from a packed state (tests/support/dense_packing.hpp) written as a checkpoint at the start of
// the transient, instead of a fill of ~10^5 steps: 1000 transient + 2000 recorded steps, stopped at step 1000
// (the last transient step) and 2000 (half way through the recording) and resumed each time.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/branch_stats.hpp"
#include "core/io.hpp"
#include "kernels/contact_kernel.hpp"
#include "run/checkpoint.hpp"
#include "cli/default_observers.hpp"
#include "run/run_driver.hpp"
#include "support/dense_packing.hpp"
#include "support/run_outputs.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;
using branch_stats::Branch;

// [grains] 12,500 on a 200 d wide silo: the integrator forks above 4096 grains per thread (3 threads from
// 12,288 grains) and the pair pipeline above 8192 candidate pairs per thread (~3 candidates per grain here,
// so 3 threads from ~8,200 grains).
constexpr std::size_t kThreadedN = 12500;

SimConfig threaded_silo(const std::string& kernel, int threads) {
  SimConfig cfg;
  cfg.silo_width = 200.0;
  cfg.silo_orifice_width = 14.0;
  cfg.silo_exit_depth = 1.0;
  cfg.particles_count = static_cast<int64_t>(kThreadedN);
  cfg.particles_diameter_min = 2.0 * test::kPackingRMin;
  cfg.particles_diameter_max = 1.1;
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  cfg.run_transient_steps = 1000;
  cfg.run_steps = 2000;
  cfg.analysis_sample_every = 100;
  cfg.output_snapshot_every = 500;  // frames written as taken: the resumed ones must be byte-identical
  cfg.validate();
  return cfg;
}

// The packed state at the start of the transient (orifice open), as a run would have checkpointed it.
CheckpointData packed_start(const SimConfig& cfg) {
  test::DensePacking dp = test::dense_packing(kThreadedN, 200, 14.0, 5);
  // The bottom rows over the orifice already falling (together, so they do not collide): they leave the
  // silo, and are re-inserted, during the recorded steps.
  for (std::size_t i = 0; i < dp.p.size(); ++i)
    if (std::fabs(dp.p.x[i]) < 6.0 && dp.p.y[i] < 4.0) dp.p.vx[i] = 0.0, dp.p.vy[i] = -8.0, dp.p.omega[i] = 0.0;
  Simulation sim(cfg, dp.p);
  sim.open_orifice();
  CheckpointData c = capture_checkpoint(sim);
  c.progress.phase = RunPhase::kTransient;
  c.progress.domain_top = sim.band_lo() + cfg.insertion_band_height;
  return c;
}

nlohmann::json run_quiet(const SimConfig& cfg, const fs::path& dir, const CheckpointData& from, int64_t stop_at) {
  RunOptions o;
  o.quiet = true;
  o.resume = &from;
  o.stop_at_step = stop_at;
  run_member(cfg, dir, o, default_observers(cfg));
  return test::read_json(dir / kSummaryFileName);  // with the keys the observers added
}

struct Case {
  std::string kernel;
  int threads;
};

class ThreadedResume : public ::testing::TestWithParam<Case> {};

TEST_P(ThreadedResume, StopsInTransientAndRecordingResumeBitwiseWithEveryThreadedBranch) {
  const auto [kernel, threads] = GetParam();
  if (!kernel_supported(test::kernel_named(kernel))) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  const SimConfig cfg = threaded_silo(kernel, threads);
  const CheckpointData start = packed_start(cfg);
  const fs::path base = test::fresh_dir("threaded_" + kernel + std::to_string(threads));
  branch_stats::reset();
  const nlohmann::json full = run_quiet(cfg, base / "full", start, -1);
  // The counters prove the branches ran, with the thread count asked for. The scalar reference has no
  // threaded pair loop (by design: it is the oracle); its runs thread the integrator only.
  const bool pipeline = kernel != "scalar";
  for (Branch b : {Branch::kPairsThreaded, Branch::kDriftThreaded, Branch::kKickThreaded}) {
    const auto c = branch_stats::get(b);
    if (b == Branch::kPairsThreaded && !pipeline) {
      EXPECT_EQ(c.runs, 0u) << branch_stats::name(b);
      continue;
    }
    EXPECT_GT(c.runs, 1000u) << branch_stats::name(b);
    EXPECT_EQ(c.max_threads, threads) << branch_stats::name(b);
  }
  if (pipeline) EXPECT_GT(branch_stats::get(Branch::kPairSpills).runs, 0u) << "no contact crossed a thread boundary";
  ASSERT_GT(full["exits_recorded"].get<int64_t>(), 0) << "the silo must drain while recording";

  const fs::path dir = base / "resumed";
  EXPECT_THROW(run_quiet(cfg, dir, start, 1000), Interrupted);  // on the last transient step
  CheckpointData c = read_checkpoint(dir / kCheckpointFileName);
  EXPECT_EQ(c.progress.phase, RunPhase::kTransient);
  EXPECT_EQ(c.progress.phase_steps, cfg.run_transient_steps);
  EXPECT_THROW(run_quiet(cfg, dir, c, 2000), Interrupted);  // half way through the recording
  c = read_checkpoint(dir / kCheckpointFileName);
  EXPECT_EQ(c.progress.phase, RunPhase::kRecorded);
  run_quiet(cfg, dir, c, -1);
  const auto resumed = test::read_json(dir / "summary.json");
  EXPECT_EQ(resumed["state_hash"], full["state_hash"]);
  EXPECT_EQ(resumed["neighbor_builds"], full["neighbor_builds"]);
  test::expect_same_outputs(base / "full", dir);
  omp_set_num_threads(1);
  fs::remove_all(base);
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const KernelInfo& k : available_kernels())
    for (int t : {2, 3}) out.push_back({std::string(k.name), t});
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, ThreadedResume, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.kernel + "_t" + std::to_string(info.param.threads); });

}  // namespace
}  // namespace dem
