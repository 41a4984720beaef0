// Owns: bitwise resume with the tangential spring (contact.k_t > 0): a chain of resumes in the fill, the
// transient and the recorded phase equals the uninterrupted run (state hash, springs, every output), for every
// kernel with contact history at 1 and 2 threads; the checkpoint carries the springs.
// Not here: resume at k_t = 0 and the format's refusals (test_checkpoint.cpp).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/default_observers.hpp"
#include "kernels/contact_kernel.hpp"
#include "run/checkpoint.hpp"
#include "run/run_driver.hpp"
#include "support/run_outputs.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// test_checkpoint.cpp's small silo (~0.3 s at k_t = 0), with the spring at 2/7 k_n.
constexpr const char* kSmallSilo = R"(
[silo]
width = 14.0
orifice_width = 6.0
[particles]
count = 200
[contact]
k_t = 285714.2857142857
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 3
transient_steps = 20000
steps = 20000
)";

nlohmann::json run_quiet(const SimConfig& cfg, const fs::path& dir, const CheckpointData* resume = nullptr,
                         int64_t stop_at = -1) {
  RunOptions o;
  o.quiet = true;
  o.resume = resume;
  o.stop_at_step = stop_at;
  return run_member(cfg, dir, o, default_observers(cfg));
}

class HistoryResume : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(HistoryResume, ChainOfResumesEqualsUninterruptedRun) {
  const auto& [kernel, threads] = GetParam();
  if (!kernel_supported(test::kernel_named(kernel))) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  SimConfig cfg = parse_config(kSmallSilo, "small silo");
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  const fs::path base = test::fresh_dir("history_resume_" + kernel + std::to_string(threads));
  const nlohmann::json full = run_quiet(cfg, base / "full");
  ASSERT_GT(full["exits_recorded"].get<int64_t>(), 0) << "the test silo must drain while recording";
  const int64_t fill = full["fill_steps"].get<int64_t>();
  const int64_t stops[] = {fill / 2, fill + cfg.run_transient_steps / 2,
                           fill + cfg.run_transient_steps + cfg.run_steps / 2};
  const fs::path dir = base / "resumed";
  EXPECT_THROW(run_quiet(cfg, dir, nullptr, stops[0]), Interrupted);
  for (int s = 0; s < 3; ++s) {
    const CheckpointData c = read_checkpoint(dir / kCheckpointFileName);
    EXPECT_GT(c.contact_history.pairs.size(), 10u) << "the checkpoint holds the pile's springs";
    EXPECT_GT(c.contact_history.walls.size(), 3u) << "and the walls'";
    if (s < 2) EXPECT_THROW(run_quiet(cfg, dir, &c, stops[s + 1]), Interrupted);
    else run_quiet(cfg, dir, &c);
  }
  const nlohmann::json resumed = test::read_json(dir / "summary.json");
  EXPECT_EQ(resumed["state_hash"], full["state_hash"]);
  EXPECT_EQ(resumed["neighbor_builds"], full["neighbor_builds"]);
  test::expect_same_outputs(base / "full", dir);
  fs::remove_all(base);
}

std::vector<std::tuple<std::string, int>> cases() {
  std::vector<std::tuple<std::string, int>> out;
  for (const KernelInfo& k : available_kernels())
    if (k.contact_history())
      for (int t : {1, 2}) out.emplace_back(std::string(k.name), t);
  return out;
}

INSTANTIATE_TEST_SUITE_P(WithHistory, HistoryResume, ::testing::ValuesIn(cases()), [](const auto& info) {
  return std::get<0>(info.param) + "_t" + std::to_string(std::get<1>(info.param));
});

}  // namespace
}  // namespace dem
