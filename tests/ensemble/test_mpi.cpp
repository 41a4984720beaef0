// Owns: the MPI scale-out test: `mpirun -np 2 silodem ensemble` equals the local ensemble bitwise (same
// seeds, same kernel). Not here: resume and seeds (test_ensemble.cpp). Skipped without MPI or mpirun.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <filesystem>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// Whether a process whose argument list holds "--out DIR" is alive: /proc read directly, since a pgrep run
// through a shell would find that shell's own command line. Zombies have an empty cmdline and do not count.
bool process_writing_into(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string error;
    const auto cmdline = try_read_file(e.path() / "cmdline", "cmdline", error);
    if (!cmdline) continue;  // it exited while we looked
    std::vector<std::string> argv;
    for (std::size_t a = 0, b; a < cmdline->size(); a = b + 1) {
      b = cmdline->find('\0', a);
      if (b == std::string::npos) b = cmdline->size();
      argv.push_back(cmdline->substr(a, b - a));
    }
    for (std::size_t k = 0; k + 1 < argv.size(); ++k)
      if (argv[k] == "--out" && argv[k + 1] == dir.string()) return true;
  }
  return false;
}

std::map<std::string, std::string> outputs(const fs::path& dir, int runs) {
  std::map<std::string, std::string> out;
  for (int k = 0; k < runs; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "member-%03d", k);
    const auto j = nlohmann::json::parse(read_file(dir / name / "summary.json"));
    out[std::string(name) + ".state_hash"] = j.at("state_hash").get<std::string>();
    out[std::string(name) + ".discharge.csv"] = read_file(dir / name / "discharge.csv");
  }
  for (const auto& e : fs::directory_iterator(dir / "merged" / "tables")) out[e.path().filename()] = read_file(e.path());
  return out;
}

TEST(Mpi, TwoRanksEqualTheLocalEnsemble) {
#ifndef SILODEM_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not on PATH";
  const fs::path mpi = test::fresh_dir("mpi_ens"), local = test::fresh_dir("mpi_local");
  const std::string args = " ensemble " + test::source_path("configs/silo_tiny.toml") +
                           " --runs 3 --quiet --set run.transient_steps=2000 --set run.steps=2000";
  // 3 members on 2 ranks: rank 0 runs members 0 and 2, rank 1 member 1 (round robin).
  const std::string cmd = "mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SILODEM_BINARY) + args +
                          " --out " + mpi.string() + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string log;
  char buf[1024];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) log.append(buf, n);
  const int rc = ::pclose(pipe);
  ASSERT_EQ(WEXITSTATUS(rc), 0) << log;
  // Rank 0 ran members 0 and 2 itself: the work really was split over the ranks.
  EXPECT_NE(log.find("2 computed here"), std::string::npos) << log;
  const auto r = test::run_silodem(args + " --out " + local.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto a = outputs(mpi, 3), b = outputs(local, 3);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) EXPECT_EQ(v, b.at(k)) << k << " differs between the MPI and the local ensemble";
  EXPECT_EQ(nlohmann::json::parse(read_file(mpi / "merged" / "summary.json")).at("members").get<int>(), 3);
  fs::remove_all(mpi);
  fs::remove_all(local);
#endif
}

// SIGTERM to mpirun reaches every rank (Open MPI forwards it): each running member checkpoints and stops;
// the same command again resumes them (summary "resumes") and ends with the uninterrupted local result.
// SIGKILL of mpirun: the ranks' parent-death signal stops them too (no rank outlives the launcher).
TEST(Mpi, SigtermCheckpointsEveryRankAndTheRerunResumesBitwise) {
#ifndef SILODEM_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not on PATH";
  const fs::path mpi = test::fresh_dir("mpi_term"), local = test::fresh_dir("mpi_term_local"),
                 orphan = test::fresh_dir("mpi_orphan");
  const std::string args = " ensemble " + test::source_path("configs/silo_tiny.toml") +
                           " --runs 2 --quiet --set run.transient_steps=2000 --set run.steps=300000"
                           " --set run.checkpoint_every=2000";
  // The members are long enough (seconds; a 30000-step member ends in a fraction of one) that the SIGTERM
  // sent once both have a checkpoint lands while both still run: checked below, not assumed.
  auto start = [&](const fs::path& out) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string cmd = "exec mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SILODEM_BINARY) +
                              args + " --out " + out.string() + " > " + out.string() + ".log 2>&1";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
      ::_exit(127);
    }
    return pid;
  };
  auto both_checkpointed = [](const fs::path& out) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      if (fs::exists(out / "member-000.tmp" / "checkpoint.bin") && fs::exists(out / "member-001.tmp" / "checkpoint.bin"))
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  };
  pid_t pid = start(mpi);
  ASSERT_TRUE(both_checkpointed(mpi));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string log = read_file(mpi.string() + ".log");
  for (int k = 0; k < 2; ++k)
    ASSERT_FALSE(fs::exists(mpi / ("member-00" + std::to_string(k)) / "summary.json"))
        << "member " << k << " ended before the SIGTERM reached it: the test's members are too short\n" << log;
  EXPECT_NE(log.find("member-000: SIGTERM: stopped at step"), std::string::npos) << log;
  EXPECT_NE(log.find("member-001: SIGTERM: stopped at step"), std::string::npos) << log;
  // The rerun's own output is kept: if a member starts again instead of resuming, it says why.
  const std::string rerun_log = mpi.string() + ".rerun.log";
  const std::string cmd = "mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SILODEM_BINARY) + args +
                          " --out " + mpi.string() + " > " + rerun_log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(rerun_log);
  const auto r = test::run_silodem(args + " --out " + local.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto a = outputs(mpi, 2), b = outputs(local, 2);
  for (const auto& [k, v] : a) EXPECT_EQ(v, b.at(k)) << k << " differs from the uninterrupted local ensemble";
  const auto resumes = nlohmann::json::parse(read_file(mpi / "merged" / "summary.json")).at("resumes");
  for (const char* m : {"member-000", "member-001"})
    EXPECT_EQ(resumes.at(m).size(), 1u) << m << " did not resume; the interrupted run's log:\n"
                                        << log << "\nthe rerun's:\n" << read_file(rerun_log);

  pid = start(orphan);
  ASSERT_TRUE(both_checkpointed(orphan));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  bool gone = false;
  for (int k = 0; k < 1200 && !gone; ++k) {  // up to 60 s (a loaded machine): the next checkpoint-grid step, then exit
    gone = !process_writing_into(orphan);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(gone) << "a rank outlived its killed launcher";
  for (const auto& d : {mpi, local, orphan}) fs::remove_all(d);
  for (const auto& f : {mpi.string() + ".log", rerun_log, orphan.string() + ".log"}) fs::remove(f);
#endif
}

}  // namespace
}  // namespace dem
