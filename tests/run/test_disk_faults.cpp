// Owns: tests of a full disk (the file-size limit, `ulimit -f`: EFBIG) while writing fields.h5, a snapshot frame, an
// ensemble's merged results and a study's figures; and of one process per run folder. Not here: the checkpoint's
// full disk (test_checkpoint.cpp).
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/ensemble_merge.hpp"
#include "core/folder_lock.hpp"
#include "core/io.hpp"
#include "run/run_summary.hpp"
#include "support/small_silo.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// The tests' small silo (tests/support/small_silo.hpp) in a short run (~1 s), frames every 1000 recorded steps, no
// checkpoint (checkpoint_every = 0 takes one every 10 min): the files it writes are config.toml (~1 kB), walls.vtp
// (~2 kB), 4 frames (~17 kB each), fields.vti (~100 kB), fields.h5 (~330 kB), tables (< 50 kB each).
std::string short_run_toml() {
  SimConfig cfg = test::small_silo();
  cfg.run_transient_steps = 2000;
  cfg.run_steps = 4000;
  cfg.run_checkpoint_every = 0;
  cfg.output_snapshot_every = 1000;
  cfg.validate();
  return cfg.to_toml();
}

// `silodem ARGS` with its output (stdout and stderr), under `ulimit -f kib` when kib > 0 (1024-byte blocks; the
// limit holds for the children too, and silodem ignores SIGXFSZ: a write past it fails with EFBIG).
test::CommandResult silodem_limited(int kib, const std::string& args) {
  const std::string limit = kib > 0 ? "ulimit -f " + std::to_string(kib) + "; " : "";
  return test::run_shell("bash -c '" + limit + "exec " + std::string(SILODEM_BINARY) + " " + args + "' 2>&1");
}

fs::path write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
  return file;
}

// Temporary files (write_file_atomic's NAME.tmp.PID, and any other *.tmp.*) anywhere under dir: a half-written file.
std::vector<std::string> temporaries_under(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  return found;
}

// Every regular file under dir (relative path -> bytes), but summary.json (wall times and the invocation).
std::map<std::string, std::string> files_under(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != kSummaryFileName)
      m[fs::relative(e.path(), dir).string()] = read_file(e.path());
  return m;
}

std::string state_hash_of(const fs::path& run_dir) {
  return nlohmann::json::parse(read_file(run_dir / kSummaryFileName))["state_hash"].get<std::string>();
}

class DiskFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = write_text(base_ / "run.toml", short_run_toml()).string();
    const auto r = silodem_limited(0, "run " + config_ + " --out " + (base_ / "reference").string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  void TearDown() override { fs::remove_all(base_); }

  // A run into `name` under the limit fails: exit status 1, the message names `file`, nothing of it half-written and
  // no summary.json; the same command without the limit then finishes with the reference's bytes.
  void expect_clean_failure_then_identical_rerun(int kib, const std::string& name, const std::string& file) {
    const fs::path dir = base_ / name;
    const std::string args = "run " + config_ + " --out " + dir.string();
    const auto failed = silodem_limited(kib, args);
    EXPECT_EQ(failed.status, 1) << failed.output;
    EXPECT_NE(failed.output.find((dir / file).string() + ": "), std::string::npos) << failed.output;
    EXPECT_FALSE(fs::exists(dir / file));
    EXPECT_FALSE(fs::exists(dir / kSummaryFileName));
    EXPECT_EQ(temporaries_under(dir), std::vector<std::string>{});
    const auto rerun = silodem_limited(0, args);
    ASSERT_EQ(rerun.status, 0) << rerun.output;
    EXPECT_EQ(state_hash_of(dir), state_hash_of(base_ / "reference"));
    EXPECT_EQ(files_under(dir), files_under(base_ / "reference"));
  }

  fs::path base_ = test::fresh_dir("disk_faults");
  std::string config_;
};

// 200 KiB: config.toml, walls.vtp and the frames fit; fields.h5 (~330 kB, the first output of the finish) does not.
TEST_F(DiskFaults, FieldsH5) { expect_clean_failure_then_identical_rerun(200, "fields", "fields.h5"); }

// 8 KiB: config.toml and walls.vtp fit; the first frame (~17 kB, written during the recorded steps) does not.
TEST_F(DiskFaults, SnapshotFrame) {
  std::string first;  // the reference's first frame: snapshots/snap-<step>.vtp
  for (const auto& e : fs::directory_iterator(base_ / "reference" / "snapshots"))
    if (first.empty() || e.path().filename().string() < first) first = e.path().filename().string();
  ASSERT_FALSE(first.empty());
  expect_clean_failure_then_identical_rerun(8, "frame", "snapshots/" + first);
}

// The ensemble's merge with its members finished (copied from a finished ensemble, so only the merge writes):
// merged/fields.h5 does not fit in 8 KiB. Then the rerun reuses the members and merges the reference's bytes.
TEST_F(DiskFaults, EnsembleMergedResults) {
  const std::string config = write_text(base_ / "member.toml", short_run_toml()).string();
  const fs::path ref = base_ / "ens_ref", dir = base_ / "ens";
  const std::string tail = " --runs 2 --jobs 2 --quiet --set output.snapshot_every=0 --out ";
  auto r = silodem_limited(0, "ensemble " + config + tail + ref.string());
  ASSERT_EQ(r.status, 0) << r.output;
  fs::create_directories(dir);
  for (const char* f : {"member-000", "member-001", "ensemble.toml"})
    fs::copy(ref / f, dir / f, fs::copy_options::recursive);
  r = silodem_limited(8, "ensemble " + config + tail + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  const fs::path merged = dir / analysis::kMergedDirName;
  EXPECT_NE(r.output.find((merged / "fields.h5").string() + ": "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(merged / "fields.h5"));
  EXPECT_FALSE(fs::exists(merged / kSummaryFileName));
  EXPECT_EQ(temporaries_under(dir), std::vector<std::string>{});
  r = silodem_limited(0, "ensemble " + config + tail + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("(0 computed here, 2 reused)"), std::string::npos) << r.output;
  EXPECT_EQ(files_under(merged), files_under(ref / analysis::kMergedDirName));
}

// A study's figures (silodem figures: the Python package): fits.json and the figure CSVs fit in 64 KiB, the first
// PNG does not. The figures fail with a non-zero exit naming the file, leave no half-written file, and the rerun
// writes the same CSVs. The study itself is run without figures (a few seconds); the rerun draws them all.
TEST_F(DiskFaults, StudyFigures) {
  const std::string study = write_text(base_ / "study.toml", R"(
[study]
runs = 1
steps = 1000
orifice_widths = [5, 6]
orifice_sweep_height = 10
heights = [8, 10]
particle_counts = [150, 200]
height_sweep_orifice = 6
snapshots_per_member = 1
[silo]
width = 20.0
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 7
transient_steps = 1000
checkpoint_every = 0
[analysis]
sample_every = 50
)").string();
  const fs::path dir = base_ / "study";
  auto r = silodem_limited(0, "study " + study + " --quiet --no-figures --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = silodem_limited(64, "figures " + dir.string());
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((dir / "figures").string()), std::string::npos) << r.output;
  EXPECT_EQ(temporaries_under(dir), std::vector<std::string>{});
  std::map<std::string, std::string> csvs;
  for (const auto& [name, bytes] : files_under(dir / "figures"))
    if (name.size() > 4 && name.substr(name.size() - 4) == ".csv") csvs[name] = bytes;
  EXPECT_FALSE(csvs.empty());
  r = silodem_limited(0, "figures " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& [name, bytes] : csvs) EXPECT_EQ(read_file(dir / "figures" / name), bytes) << name;
}

// Two `silodem run --out DIR` at once: the second is refused (exit 2, the folder named) before it writes anything,
// and the first finishes undisturbed.
TEST_F(DiskFaults, SecondRunInTheSameFolderIsRefused) {
  const fs::path dir = base_ / "twice";
  const std::string first_cmd = std::string(SILODEM_BINARY) + " run " + config_ + " --set run.steps=20000 --out " +
                                dir.string() + " 2>&1";
  FILE* first = ::popen(first_cmd.c_str(), "r");
  const auto t0 = std::chrono::steady_clock::now();
  // config.toml is written after the lock is taken.
  while (!fs::exists(dir / "config.toml") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto second = silodem_limited(0, "run " + config_ + " --out " + dir.string());
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, first)) out.append(buf, n);
  const int rc = ::pclose(first);
  EXPECT_EQ(second.status, 2) << second.output;
  EXPECT_NE(second.output.find(dir.string() + ": another silodem run is writing in this folder"), std::string::npos)
      << second.output;
  EXPECT_EQ(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, 0) << out;
  EXPECT_TRUE(fs::exists(dir / kSummaryFileName));
}

// The same lock, held here (lock_folder is the one every command takes): a run and a resume in that folder are
// refused, and so is an ensemble whose DIR/.lock is held.
TEST_F(DiskFaults, HeldFolderLockRefusesRunResumeAndEnsemble) {
  const fs::path run_dir = base_ / "held_run";
  auto r = silodem_limited(0, "run " + config_ + " --stop-at-step 1000 --out " + run_dir.string());
  ASSERT_EQ(r.status, 3) << r.output;
  lock_folder(run_dir, "test is holding the lock");
  r = silodem_limited(0, "run --resume " + run_dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(run_dir.string() + ": another silodem run is writing in this folder"), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(run_dir / "checkpoint.bin")) << "the refused resume left the checkpoint alone";
  const fs::path ens = base_ / "held_ensemble";
  fs::create_directories(ens);
  lock_folder(ens / kLockFileName, "test is holding the lock");
  r = silodem_limited(0, "ensemble " + config_ + " --runs 1 --quiet --out " + ens.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(ens.string() + ": another silodem ensemble is running in this folder"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(ens / "member-000.tmp"));
}

}  // namespace
}  // namespace dem
