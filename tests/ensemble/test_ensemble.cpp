// Owns: tests of `silodem ensemble` (resume after SIGKILL without recomputing, merged == uninterrupted, seeds,
// refusal of a foreign config) and of the study's case list against configs/paper-*.toml.
// Not here: the merge's statistics (analysis tests), figures (test_figures.cpp), MPI (test_mpi.cpp).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "ensemble/ensemble.hpp"
#include "core/io.hpp"
#include "ensemble/study.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// Short members of the tiny silo: a few seconds each (fill ~5000 steps, then 2000 + 2000).
const std::string kTinySets = " --set run.transient_steps=2000 --set run.steps=2000 --set analysis.sample_every=50";

std::string tiny_config() { return test::source_path("configs/silo_tiny.toml"); }

std::string state_hash(const fs::path& member) {
  return nlohmann::json::parse(read_file(member / "summary.json")).at("state_hash").get<std::string>();
}

// Every merged table, byte for byte, plus the merged summary's deterministic keys.
std::map<std::string, std::string> merged_fingerprint(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir / "merged" / "tables")) out[e.path().filename()] = read_file(e.path());
  auto j = nlohmann::json::parse(read_file(dir / "merged" / "summary.json"));
  for (const char* k : {"members", "discharge_rate", "discharge_rate_se", "samples"})
    if (j.contains(k)) out[std::string("summary.") + k] = j[k].dump();
  return out;
}

TEST(Ensemble, ResumesAfterSigkillWithoutRecomputingAndMatchesAnUninterruptedRun) {
  const fs::path dir = test::fresh_dir("ens_resume"), ref = test::fresh_dir("ens_ref");
  constexpr int kRuns = 4;
  // Start the ensemble in its own process group, so one SIGKILL takes the scheduler and its members down
  // together, as a crash or an OOM kill of the job would.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string cmd = std::string(SILODEM_BINARY) + " ensemble " + tiny_config() + " --runs 4 --jobs 2 --quiet --out " +
                            dir.string() + kTinySets + " > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  // Kill as soon as the first member is finished (members 2 and 3 cannot have started then: jobs = 2).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!member_finished(dir, 0) && !member_finished(dir, 1) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  // waitpid reaps the shell only: the ensemble process it started may still be dying (and holding the folder's
  // lock) on a loaded machine. Wait until no process of the group is left, as a user's rerun after a crash would.
  const auto gone_by = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (::kill(-pid, 0) == 0 && std::chrono::steady_clock::now() < gone_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::map<int, fs::file_time_type> finished;
  for (int k = 0; k < kRuns; ++k)
    if (member_finished(dir, k)) finished[k] = fs::last_write_time(dir / member_name(k) / "summary.json");
  ASSERT_GE(finished.size(), 1u) << "no member finished before the kill";
  ASSERT_LT(finished.size(), static_cast<std::size_t>(kRuns)) << "the kill came too late to test resume";
  EXPECT_FALSE(fs::exists(dir / "merged" / "summary.json"));

  const auto rerun = test::run_silodem("ensemble " + tiny_config() + " --runs 4 --jobs 2 --out " + dir.string() + kTinySets);
  ASSERT_EQ(rerun.status, 0) << rerun.output;
  EXPECT_NE(rerun.output.find(std::to_string(finished.size()) + " reused"), std::string::npos) << rerun.output;
  for (const auto& [k, t] : finished)
    EXPECT_EQ(fs::last_write_time(dir / member_name(k) / "summary.json"), t) << member_name(k) << " was recomputed";
  for (int k = 0; k < kRuns; ++k) {
    EXPECT_TRUE(member_finished(dir, k));
    EXPECT_FALSE(fs::exists(dir / (member_name(k) + ".tmp"))) << "leftover temporary folder";
  }
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "merged" / "summary.json")).at("members").get<int>(), kRuns);

  const auto fresh = test::run_silodem("ensemble " + tiny_config() + " --runs 4 --quiet --out " + ref.string() + kTinySets);
  ASSERT_EQ(fresh.status, 0) << fresh.output;
  for (int k = 0; k < kRuns; ++k)
    EXPECT_EQ(state_hash(dir / member_name(k)), state_hash(ref / member_name(k))) << member_name(k);
  EXPECT_EQ(merged_fingerprint(dir), merged_fingerprint(ref));

  // Same seed, same result: member 0's resolved config run again by `silodem run`.
  const fs::path again = test::fresh_dir("ens_again");
  const auto one = test::run_silodem("run " + (ref / "member-000" / "config.toml").string() + " --out " + again.string());
  ASSERT_EQ(one.status, 0) << one.output;
  EXPECT_EQ(state_hash(again), state_hash(ref / "member-000"));
  // Different seeds, different members.
  EXPECT_NE(state_hash(ref / "member-000"), state_hash(ref / "member-001"));
  for (const auto& d : {dir, ref, again}) fs::remove_all(d);
}

TEST(Ensemble, SigintCheckpointsRunningMembersAndTheRerunContinuesThemBitwise) {
  const fs::path dir = test::fresh_dir("ens_sigint"), ref = test::fresh_dir("ens_sigint_ref");
  // Long enough recorded phase that the members are still running when the first checkpoint exists.
  const std::vector<std::string> sets = {"run.steps=20000", "run.transient_steps=2000", "run.checkpoint_every=2000"};
  std::string set_args;
  for (const auto& s : sets) set_args += " --set " + s;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out = dir.string();
    std::vector<std::string> args = {SILODEM_BINARY, "ensemble", tiny_config(), "--runs", "2", "--jobs", "2", "--quiet",
                                     "--out", out};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(SILODEM_BINARY, argv.data());
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir / "member-000.tmp" / "checkpoint.bin") && !fs::exists(dir / "member-001.tmp" / "checkpoint.bin") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGINT);  // the scheduler only: it must forward the stop to its members
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  int checkpointed = 0;
  for (int k = 0; k < 2; ++k) checkpointed += fs::exists(dir / (member_name(k) + ".tmp") / "checkpoint.bin");
  ASSERT_GE(checkpointed, 1) << "no member left a checkpoint after SIGINT";

  const auto rerun = test::run_silodem("ensemble " + tiny_config() + " --runs 2 --jobs 2 --out " + dir.string() + set_args);
  ASSERT_EQ(rerun.status, 0) << rerun.output;
  bool resumed = false;
  for (int k = 0; k < 2; ++k)
    resumed = resumed || read_file(dir / member_name(k) / "log.txt").find("resuming at step") != std::string::npos;
  EXPECT_TRUE(resumed) << "no member continued from its checkpoint";
  EXPECT_FALSE(fs::exists(dir / "member-000" / "checkpoint.bin"));  // a resume point, not a result

  const auto fresh = test::run_silodem("ensemble " + tiny_config() + " --runs 2 --quiet --out " + ref.string() + set_args);
  ASSERT_EQ(fresh.status, 0) << fresh.output;
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(state_hash(dir / member_name(k)), state_hash(ref / member_name(k))) << member_name(k);
  EXPECT_EQ(merged_fingerprint(dir), merged_fingerprint(ref));
  fs::remove_all(dir);
  fs::remove_all(ref);
}

// A rebuild while an ensemble runs replaces the binary's file: members started after it must still run (the
// running image, not the file: a study failed here with "exit status 127" at its second case).
TEST(Ensemble, MembersStartAfterTheBinaryFileIsGone) {
  const fs::path dir = test::fresh_dir("ens_gone"), bin_dir = test::fresh_dir("ens_gone_bin");
  fs::create_directories(bin_dir);
  const fs::path bin = bin_dir / "silodem";
  fs::copy_file(SILODEM_BINARY, bin);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<std::string> args = {bin.string(), "ensemble", tiny_config(), "--runs", "3", "--jobs", "1", "--quiet",
                                     "--out", dir.string(), "--set", "run.transient_steps=2000", "--set",
                                     "run.steps=30000"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(dir / "member-000.tmp") && !member_finished(dir, 0) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const bool member1_started = fs::exists(dir / "member-001.tmp") || member_finished(dir, 1);
  fs::remove(bin);  // the first member is running (~1 s); members 1 and 2 start after the file is gone
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_FALSE(member1_started) << "member 1 started before the binary was deleted: the test proved nothing";
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(fs::exists(dir / member_name(k) / "summary.json")) << member_name(k);
  const std::string command = nlohmann::json::parse(read_file(dir / member_name(2) / "summary.json"))
                                  .at("command_line").get<std::string>();
  EXPECT_EQ(command.rfind(bin.string() + " run ", 0), 0u) << "argv[0] names the binary, not its deleted file: "
                                                           << command;
  fs::remove_all(dir);
  fs::remove_all(bin_dir);
}

TEST(Ensemble, MemberSeedsAreDistinctAndSingleThreaded) {
  SimConfig base;
  base.run_seed = 7;
  base.run_threads = 4;
  std::set<int64_t> seeds;
  for (int k = 0; k < 50; ++k) {
    const SimConfig m = member_config(base, k);
    EXPECT_EQ(m.run_threads, 1);
    seeds.insert(m.run_seed);
  }
  EXPECT_EQ(seeds.size(), 50u);
  EXPECT_EQ(member_config(base, 3).run_seed, member_config(base, 3).run_seed);
  EXPECT_EQ(member_name(7), "member-007");
}

TEST(Ensemble, RefusesToResumeAFolderOfAnotherConfig) {
  const fs::path dir = test::fresh_dir("ens_foreign");
  ensure_directory(dir);
  SimConfig other = load_config(tiny_config());
  for (const char* set : {"run.transient_steps=2000", "run.steps=2000", "analysis.sample_every=50"})
    apply_override(other, set);
  other.silo_orifice_width = 5.0;  // the one difference
  write_file_atomic(dir / "ensemble.toml", other.to_toml());
  const auto r = test::run_silodem("ensemble " + tiny_config() + " --runs 1 --out " + dir.string() + kTinySets);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("orifice_width"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "member-000.tmp"));
  fs::remove_all(dir);
}

TEST(Study, PaperCasesMatchThePerCaseConfigs) {
  const StudyPlan plan = load_study(test::source_path("configs/paper.toml"));
  EXPECT_EQ(plan.runs, 50);
  EXPECT_EQ(plan.steps, 1000000);
  const auto cases = plan.cases();
  ASSERT_EQ(cases.size(), 12u);  // 6 D at H = 250, plus the 6 other heights at D = 14
  const std::map<double, int64_t> paper_n = {{50, 2150},   {100, 4300},  {150, 6505}, {200, 8700},
                                             {250, 10920}, {300, 13160}, {350, 15345}};
  for (const auto& c : cases) {
    EXPECT_EQ(c.particles, paper_n.at(c.height)) << c.name();
    const SimConfig from_study = plan.case_config(c);
    EXPECT_EQ(from_study.silo_width, 40.0);
    const SimConfig standalone = load_config(test::source_path("configs/paper-" + c.name() + ".toml"));
    EXPECT_EQ(from_study.to_toml(), standalone.to_toml()) << "configs/paper-" << c.name() << ".toml drifted";
  }
  EXPECT_EQ(cases.front().name(), "D9-H250");
  EXPECT_EQ(cases.back().name(), "D14-H350");
}

TEST(Study, QuickStudyHasEveryFigureTypeAndOverridesApply) {
  StudyPlan plan = load_study(test::source_path("configs/quick-study.toml"));
  EXPECT_GE(plan.orifice_widths.size(), 2u);  // Beverloo fit and every D-sweep figure
  EXPECT_GE(plan.heights.size(), 2u);         // Fig. 2
  apply_study_overrides(plan, {"run.transient_steps=123"}, 3, 456);
  EXPECT_EQ(plan.runs, 3);
  const SimConfig c = plan.case_config(plan.cases().front());
  EXPECT_EQ(c.run_steps, 456);
  EXPECT_EQ(c.run_transient_steps, 123);
  EXPECT_THROW(apply_study_overrides(plan, {"run.no_such_key=1"}, 0, 0), ConfigError);
}

}  // namespace
}  // namespace dem
