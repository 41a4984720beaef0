// Owns: bitwise resume with the tangential spring (contact.k_t > 0) and with rolling resistance (contact.rolling
// = "sds", with and without the spring): a chain of resumes in the fill, the transient and the recorded phase
// equals the uninterrupted run (state hash, springs, every output), for every kernel with the law at 1 and 2
// threads; the checkpoint carries the springs and rolling displacements.
// Not here: resume at k_t = 0 and the format's refusals (test_checkpoint.cpp).
#include <gtest/gtest.h>

#include <algorithm>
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

// The law of a case: the spring alone, the spring with rolling resistance, rolling resistance alone.
enum class Law { kSpring, kSpringRolling, kRolling };

class HistoryResume : public ::testing::TestWithParam<std::tuple<std::string, int, Law>> {};

TEST_P(HistoryResume, ChainOfResumesEqualsUninterruptedRun) {
  const auto& [kernel, threads, law] = GetParam();
  if (!kernel_supported(test::kernel_named(kernel))) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  SimConfig cfg = test::small_silo(kernel, threads);
  if (law != Law::kRolling) cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;  // the spring at 2/7 k_n
  if (law != Law::kSpring) cfg.contact_rolling = "sds";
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
    if (law != Law::kSpring) {
      auto rolled = [](const std::vector<ShearSpring>& v) {
        return std::count_if(v.begin(), v.end(), [](const ShearSpring& e) { return e.roll != 0.0; });
      };
      EXPECT_GT(rolled(c.contact_history.pairs), 10) << "the rolling displacements too";
      EXPECT_GT(rolled(c.contact_history.walls), 3);
    }
    if (s < 2) EXPECT_THROW(run_quiet(cfg, dir, &c, stops[s + 1]), Interrupted);
    else run_quiet(cfg, dir, &c);
  }
  const nlohmann::json resumed = test::read_json(dir / "summary.json");
  EXPECT_EQ(resumed["state_hash"], full["state_hash"]);
  EXPECT_EQ(resumed["neighbor_builds"], full["neighbor_builds"]);
  test::expect_same_outputs(base / "full", dir);
  fs::remove_all(base);
}

std::vector<std::tuple<std::string, int, Law>> cases() {
  std::vector<std::tuple<std::string, int, Law>> out;
  for (const KernelInfo& k : available_kernels()) {
    if (k.contact_history())
      for (int t : {1, 2}) out.emplace_back(std::string(k.name), t, Law::kSpring);
    if (k.implements(ContactLaw::kSpringRolling))
      for (int t : {1, 2}) out.emplace_back(std::string(k.name), t, Law::kSpringRolling);
    if (k.implements(ContactLaw::kViscousRolling)) out.emplace_back(std::string(k.name), 1, Law::kRolling);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(WithHistory, HistoryResume, ::testing::ValuesIn(cases()), [](const auto& info) {
  const Law law = std::get<2>(info.param);
  return std::get<0>(info.param) + "_t" + std::to_string(std::get<1>(info.param)) +
         (law == Law::kSpring ? "" : law == Law::kSpringRolling ? "_rolling" : "_rolling_no_spring");
});

}  // namespace
}  // namespace dem
