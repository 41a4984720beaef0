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
#include "support/small_silo.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

using test::run_quiet;

class HistoryResume : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(HistoryResume, ChainOfResumesEqualsUninterruptedRun) {
  const auto& [kernel, threads] = GetParam();
  if (!kernel_supported(test::kernel_named(kernel))) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  SimConfig cfg = test::small_silo(kernel, threads);
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;  // the spring at 2/7 k_n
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
