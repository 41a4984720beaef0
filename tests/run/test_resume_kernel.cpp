// Owns: resuming under another spelling of run.kernel: `auto` that resolves to the kernel the checkpoint ran is
// the same config (the run goes on bitwise, under the spelling it started with); another kernel is refused,
// naming both. Not here: the other config keys (test_checkpoint.cpp), the bad-input table (tests/cli/).
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/io.hpp"
#include "kernels/contact_kernel.hpp"
#include "run/checkpoint.hpp"
#include "support/run_outputs.hpp"
#include "support/small_silo.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// What `auto` picks here (DEM_KERNEL included: the silodem the tests spawn inherits it), and a kernel that runs
// here but is not that one (scalar runs anywhere; when auto picks scalar, the next supported kernel).
std::string auto_pick() { return std::string(select_kernel("auto").name); }
std::string other_than_auto() {
  for (const auto& k : available_kernels())
    if (kernel_supported(k) && k.name != auto_pick()) return std::string(k.name);
  return "";
}

// The small silo with run.kernel = "auto" (kSmallSilo spells it "scalar").
std::string auto_silo_text() {
  std::string text = test::kSmallSilo;
  const std::string from = "kernel = \"scalar\"";
  text.replace(text.find(from), from.size(), "kernel = \"auto\"");
  return text;
}

// Every output file byte for byte, and the summaries' deterministic parts but their command lines (one says
// --kernel K, the other --resume DIR).
void expect_same_run(const fs::path& a, const fs::path& b) {
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    const auto rel = fs::relative(e.path(), a);
    if (!e.is_regular_file() || rel == "summary.json") continue;
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_EQ(read_file(e.path()), read_file(b / rel)) << rel << " differs";
  }
  auto summary = [](const fs::path& dir) {
    auto s = test::deterministic_part(test::read_json(dir / "summary.json"));
    s.erase("command_line");
    return s;
  };
  EXPECT_EQ(summary(a), summary(b));
}

TEST(ResumeKernel, AutoThatPicksTheCheckpointsKernelIsTheSameConfigAndKeepsItsSpelling) {
  const CheckpointData c = capture_checkpoint(Simulation(test::small_silo(auto_pick())));
  SimConfig now = test::small_silo("auto");
  EXPECT_NO_THROW(check_checkpoint_config(c, now, "ck"));
  EXPECT_EQ(now.run_kernel, auto_pick()) << "the run goes on under the spelling it started with";
  // And the other way round: a checkpoint of `auto`, resumed naming the kernel auto picked.
  const CheckpointData a = capture_checkpoint(Simulation(test::small_silo("auto")));
  SimConfig named = test::small_silo(auto_pick());
  EXPECT_NO_THROW(check_checkpoint_config(a, named, "ck"));
  EXPECT_EQ(named.run_kernel, "auto");
}

TEST(ResumeKernel, AutoThatPicksAnotherKernelIsRefusedNamingBoth) {
  const std::string other = other_than_auto();
  if (other.empty()) GTEST_SKIP() << "only one kernel runs here";
  const CheckpointData c = capture_checkpoint(Simulation(test::small_silo(other)));
  SimConfig now = test::small_silo("auto");
  try {
    check_checkpoint_config(c, now, "ck");
    FAIL() << "accepted a checkpoint of kernel " << other << " for auto, which picks " << auto_pick();
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.kernel (checkpoint '" + other + "', now 'auto')"), std::string::npos) << m;
    EXPECT_NE(m.find("the checkpoint ran kernel " + other + ", run.kernel 'auto' resolves to " + auto_pick()),
              std::string::npos)
        << m;
  }
  EXPECT_EQ(now.run_kernel, "auto") << "a refused config is not respelled";
  // Another key differing as well: refused over that key, run.kernel (the same kernel) not named.
  const CheckpointData same_kernel = capture_checkpoint(Simulation(test::small_silo(auto_pick())));
  SimConfig more_steps = test::small_silo("auto");
  more_steps.run_steps += 1;
  try {
    check_checkpoint_config(same_kernel, more_steps, "ck");
    FAIL() << "accepted a checkpoint of another run.steps";
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.steps"), std::string::npos) << m;
    EXPECT_EQ(m.find("run.kernel"), std::string::npos) << m;
  }
}

// The command line: run --kernel K (K = what auto picks) stopped mid-run, then resumed with the config
// alone (run.kernel = auto): it finishes, every output byte-identical to the uninterrupted `--kernel K` run.
// A stop with --kernel of another kernel is refused (exit 2) naming both kernels.
TEST(ResumeKernel, CliResumeWithAutoOfTheSameKernelIsBitwiseAndOfAnotherIsRefused) {
  const fs::path base = test::fresh_dir("resume_kernel");
  fs::create_directories(base);
  const std::string cfg = (base / "silo.toml").string();
  std::ofstream(cfg) << auto_silo_text();
  const std::string pick = auto_pick();
  auto r = test::run_silodem("run " + cfg + " --kernel " + pick + " --out " + (base / "full").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = test::run_silodem("run " + cfg + " --kernel " + pick + " --out " + (base / "part").string() +
                        " --stop-at-step 30000");
  ASSERT_EQ(r.status, 3) << r.output;
  r = test::run_silodem("run " + cfg + " --resume " + (base / "part").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  expect_same_run(base / "full", base / "part");

  const std::string other = other_than_auto();
  if (!other.empty()) {
    r = test::run_silodem("run " + cfg + " --kernel " + other + " --out " + (base / "other").string() +
                          " --stop-at-step 30000");
    ASSERT_EQ(r.status, 3) << r.output;
    r = test::run_silodem("run " + cfg + " --resume " + (base / "other").string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("run.kernel (checkpoint '" + other + "', now 'auto')"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("resolves to " + pick), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(base / "other" / kCheckpointFileName)) << "a refused resume leaves the checkpoint";
  }
  fs::remove_all(base);
}

}  // namespace
}  // namespace dem
