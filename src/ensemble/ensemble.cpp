// Owns: the ensemble scheduler: local members as `silodem run` child processes (isolated: each sets its own
// OpenMP threads), MPI members in-process per rank, atomic member folders, resume, progress, merge.
// Not here: one member's physics and outputs (run_driver.cpp), the merge (analysis/ensemble_merge.hpp).
#include "ensemble/ensemble.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "analysis/ensemble_merge.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "ensemble/piles.hpp"
#include "core/child_process.hpp"
#include "core/io.hpp"
#include "core/rng.hpp"
#include "run/checkpoint.hpp"
#include "run/run_driver.hpp"
#include "run/signals.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

constexpr double kProgressEverySeconds = 30.0;  // [s] heartbeat line while members run (non-tty logs)
constexpr int kPollMillis = 200;                // [ms] child polling period; only latency of the scheduler

using Clock = std::chrono::steady_clock;

// SIGINT/SIGTERM while members run (signals.hpp's flag): the scheduler forwards the signal to its members
// (each checkpoints and stops), waits for them, and exits; a rerun resumes from those checkpoints. Without
// this, Ctrl-C would kill the scheduler first and PR_SET_PDEATHSIG would kill the members before their
// checkpoint was written.

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

fs::path member_dir(const fs::path& dir, int k) { return dir / member_name(k); }
fs::path member_tmp(const fs::path& dir, int k) { return dir / (member_name(k) + ".tmp"); }

// The ensemble's identity: the base config. Resuming with another config would mix members of two studies.
void check_or_store_base(const SimConfig& base, const fs::path& dir) {
  if (fs::exists(dir / "ensemble.toml")) return check_ensemble_config(base, dir);
  write_file_atomic(dir / "ensemble.toml", base.to_toml());
}

// Exclusive lock on DIR/.lock for the process's lifetime: two local ensembles in one folder would race.
void lock_directory(const fs::path& dir) {
  const fs::path lock = dir / ".lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(lock.string() + ": cannot create lock file");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw ConfigError(dir.string() + ": another silodem ensemble is running in this folder");
  // fd stays open (and locked) until exit.
}

// An interrupted attempt that left a checkpoint (and the very input it was started from) is continued.
bool resumable(const SimConfig& base, const fs::path& dir, int k) {
  const fs::path tmp = member_tmp(dir, k);
  if (!fs::exists(tmp / "checkpoint.bin") || !fs::exists(tmp / "input.toml")) return false;
  try {
    return read_file(tmp / "input.toml") == member_config(base, k).to_toml();
  } catch (const std::exception&) {
    return false;
  }
}

void write_member_input(const SimConfig& base, const fs::path& dir, int k) {
  const fs::path tmp = member_tmp(dir, k);
  fs::remove_all(tmp);  // a crashed attempt's leftovers
  ensure_directory(tmp);
  write_file_atomic(tmp / "input.toml", member_config(base, k).to_toml());
}

const std::string& pile_of(const EnsembleOptions& opts, int k) {
  static const std::string own;
  return k < static_cast<int>(opts.member_piles.size()) ? opts.member_piles[k] : own;
}

// A fresh start of member k: its input.toml, and with a shared pile its start checkpoint (the pile with its config),
// which `silodem run --resume` continues like any checkpoint. Returns that checkpoint (nullopt: its own fill).
std::optional<CheckpointData> start_member(const SimConfig& base, const fs::path& dir, int k,
                                           const EnsembleOptions& opts) {
  const std::string& pile = pile_of(opts, k);
  if (pile.empty()) {
    write_member_input(base, dir, k);
    return std::nullopt;
  }
  CheckpointData c = member_start_from_pile(opts.piles_dir, pile, member_config(base, k));  // refuses a bad pile first
  write_member_input(base, dir, k);
  write_checkpoint(member_tmp(dir, k) / kCheckpointFileName, c);
  return c;
}

// Moves a complete member into place: the folder appears with its summary.json or not at all.
void publish_member(const fs::path& dir, int k) {
  const fs::path tmp = member_tmp(dir, k);
  if (!fs::exists(tmp / "summary.json"))
    throw RunError(member_name(k) + ": finished without summary.json (log: " + (tmp / "log.txt").string() + ")");
  fs::remove(tmp / "input.toml");
  fs::remove(tmp / "checkpoint.bin");  // a resume point, not a result
  const fs::path final_dir = member_dir(dir, k);
  fs::remove_all(final_dir);  // only an unfinished folder can be here (finished ones are never rerun)
  std::error_code ec;
  fs::rename(tmp, final_dir, ec);
  if (ec) throw OutputError(final_dir.string() + ": cannot rename member into place: " + ec.message());
  // Make the rename durable before the member counts as finished.
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Starts `silodem run input.toml --out tmp` with stdout and stderr in tmp/log.txt. The child dies with
// the scheduler (PR_SET_PDEATHSIG), so a killed ensemble leaves no orphan writing into its folder.
pid_t spawn_member(const fs::path& exe, const fs::path& dir, int k, bool resume) {
  const fs::path tmp = member_tmp(dir, k);
  ChildSpec spec;
  spec.exe = exe;
  spec.args = resume ? std::vector<std::string>{"run", "--resume", tmp.string()}
                     : std::vector<std::string>{"run", (tmp / "input.toml").string(), "--out", tmp.string()};
  spec.log = tmp / "log.txt";
  spec.append_log = resume;
  // Its own process group: a Ctrl-C at the terminal reaches the scheduler alone, which forwards it once (a
  // member getting it twice, from the terminal and the scheduler, would die at once without a checkpoint).
  spec.own_process_group = true;
  const pid_t pid = spawn_child(spec);
  if (pid < 0) throw RunError("cannot fork a member process");
  return pid;
}

std::string tail_of_log(const fs::path& log) {
  try {
    std::string s = read_file(log);
    if (s.size() > 600) s = "..." + s.substr(s.size() - 600);
    return s;
  } catch (const std::exception&) {
    return "(no log)";
  }
}

class ProgressLine {
 public:
  ProgressLine(std::string label, int total, int reused, int jobs, bool quiet)
      : label_(std::move(label)), total_(total), done_(reused), jobs_(jobs), quiet_(quiet), start_(Clock::now()),
        last_(start_) {}
  void member_finished(double seconds) {
    ++done_;
    ++finished_here_;
    member_seconds_ += seconds;
  }
  void print(int running, bool force) {
    const auto now = Clock::now();
    if (quiet_ || (!force && seconds_between(last_, now) < kProgressEverySeconds)) return;
    last_ = now;
    std::ostringstream s;
    s << "ensemble" << (label_.empty() ? "" : " " + label_) << ": " << done_ << "/" << total_ << " members done, "
      << running << " running";
    if (finished_here_ > 0) {
      // Remaining members run `jobs_` at a time, each taking the mean time of those finished so far.
      const double mean = member_seconds_ / finished_here_;
      const double eta = mean * static_cast<double>(total_ - done_) / std::max(1, jobs_);
      s << ", " << static_cast<int>(mean) << " s per member, ETA " << static_cast<int>(eta) << " s";
    } else {
      s << ", ETA after the first member";
    }
    s << " (" << static_cast<int>(seconds_between(start_, now)) << " s elapsed)";
    std::fprintf(stderr, "%s\n", s.str().c_str());
    std::fflush(stderr);
  }

 private:
  std::string label_;
  int total_, done_, jobs_;
  bool quiet_;
  Clock::time_point start_, last_;
  int finished_here_ = 0;
  double member_seconds_ = 0.0;
};

// Local scheduler: up to `jobs` children at a time; on a failure no new member starts, running ones finish.
void run_local(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo, int jobs,
               const EnsembleOptions& opts, ProgressLine& progress) {
  const fs::path exe = self_executable();
  struct Running {
    int k;
    Clock::time_point t0;
    bool resumed;  // from a checkpoint of its own (a start from a pile is not: failing there is a failure)
  };
  std::map<pid_t, Running> running;
  std::vector<int> queue(todo.rbegin(), todo.rend());  // back = next
  std::string failure;
  const StopSignalScope signals;
  bool forwarded = false;
  while (!queue.empty() || !running.empty()) {
    while (failure.empty() && !pending_stop_signal() && !queue.empty() && static_cast<int>(running.size()) < jobs) {
      const int k = queue.back();
      queue.pop_back();
      const bool resume = resumable(base, dir, k);
      bool from_pile = false;
      try {
        from_pile = !resume && start_member(base, dir, k, opts).has_value();
      } catch (const std::exception& e) {  // a pile it cannot start from: no new member starts, running ones finish
        failure = member_name(k) + ": " + e.what();
        break;
      }
      running[spawn_member(exe, dir, k, resume || from_pile)] = {k, Clock::now(), resume};
      progress.print(static_cast<int>(running.size()), true);
    }
    if (running.empty()) break;
    if (pending_stop_signal() && !forwarded) {
      for (const auto& [pid, r] : running) ::kill(pid, pending_stop_signal());
      forwarded = true;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(kPollMillis));
      progress.print(static_cast<int>(running.size()), false);
      continue;
    }
    if (pid < 0) throw RunError("waitpid failed while members were running");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    const int k = r.k;
    running.erase(it);
    const bool ok = exit_status_from_wait(status) == 0;
    if (ok) {
      publish_member(dir, k);
      progress.member_finished(seconds_between(r.t0, Clock::now()));
    } else if (pending_stop_signal()) {
      // Stopped on request: its checkpoint (if any) stays in member-NNN.tmp for the rerun.
    } else if (r.resumed) {
      // A checkpoint that cannot be continued (format change, corruption): start the member afresh.
      std::fprintf(stderr, "ensemble: %s: resuming its checkpoint failed; starting it again (log %s)\n",
                   member_name(k).c_str(), (member_tmp(dir, k) / "log.txt").string().c_str());
      fs::remove(member_tmp(dir, k) / "checkpoint.bin");
      queue.push_back(k);
    } else if (failure.empty()) {
      std::ostringstream s;
      s << member_name(k) << " failed ("
        << (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                              : "signal " + std::to_string(WTERMSIG(status)))
        << "); its log " << (member_tmp(dir, k) / "log.txt").string() << " ends:\n"
        << tail_of_log(member_tmp(dir, k) / "log.txt");
      failure = s.str();
    }
    progress.print(static_cast<int>(running.size()), true);
  }
  if (!failure.empty()) throw RunError(failure);
  if (pending_stop_signal())
    throw RunError(std::string("stopped by ") + (pending_stop_signal() == SIGINT ? "SIGINT" : "SIGTERM") +
                   "; finished members are kept and interrupted ones resume from their checkpoints: rerun the "
                   "same command");
}

// MPI rank: its members one at a time, in this process (a rank is already an isolated process). Goes through
// the same input.toml as a child process would, so both paths run the identical config, and continues a
// member from its checkpoint exactly as a local rerun does. SIGINT/SIGTERM (mpirun forwards them to the
// ranks) make the running member checkpoint and stop. A rank whose launcher dies gets SIGTERM
// (PR_SET_PDEATHSIG), checkpoints, and exits without the collectives it could no longer complete.
void run_in_process(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo,
                    const EnsembleOptions& eopts, ProgressLine& progress) {
  const ObserverFactory& observers = eopts.observers;
  const pid_t launcher = ::getppid();
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  const StopSignalScope signals;
  if (::getppid() != launcher) std::raise(SIGTERM);  // it died before the prctl: stop now (checkpoint-free)
  for (const int k : todo) {
    if (pending_stop_signal()) break;
    const auto t0 = Clock::now();
    const fs::path tmp = member_tmp(dir, k);
    std::optional<CheckpointData> ck;
    if (resumable(base, dir, k)) {
      try {
        ck = read_checkpoint(tmp / kCheckpointFileName);
      } catch (const CheckpointError& e) {  // as run_local: a checkpoint that cannot be continued restarts it
        std::fprintf(stderr, "ensemble: %s: %s; starting it again\n", member_name(k).c_str(), e.what());
      }
    }
    if (!ck) ck = start_member(base, dir, k, eopts);
    const SimConfig cfg = load_config((tmp / "input.toml").string());
    RunOptions opts;
    opts.quiet = true;
    opts.resume = ck ? &*ck : nullptr;
    try {
      run_member(cfg, tmp, opts, observers(cfg));
    } catch (const Interrupted& e) {
      if (::getppid() != launcher) {  // orphaned: nobody to report to, and MPI collectives would hang
        std::fprintf(stderr, "ensemble: %s: %s; the launcher is gone, exiting\n", member_name(k).c_str(), e.what());
        std::_Exit(128 + SIGTERM);
      }
      throw RunError(member_name(k) + ": " + e.what() + "; rerun the same command to continue");
    }
    publish_member(dir, k);
    progress.member_finished(seconds_between(t0, Clock::now()));
    progress.print(0, true);
  }
  if (const int sig = pending_stop_signal())
    throw RunError(std::string("stopped by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                   "; finished members are kept and interrupted ones resume from their checkpoints: rerun the "
                   "same command");
}

}  // namespace

SimConfig member_config(const SimConfig& base, int k) {
  SimConfig cfg = base;
  cfg.run_seed = static_cast<int64_t>(member_seed(static_cast<uint64_t>(base.run_seed), static_cast<uint64_t>(k)));
  cfg.run_threads = 1;
  return cfg;
}

std::string member_name(int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "member-%03d", k);
  return buf;
}

void check_ensemble_config(const SimConfig& base, const fs::path& dir) {
  const fs::path path = dir / "ensemble.toml";
  if (!fs::exists(path)) return;
  const std::string mine = base.to_toml();
  const std::string stored = read_file<ConfigError>(path, "ensemble config");
  if (stored != mine)
    throw ConfigError(dir.string() + " holds an ensemble of another config (" +
                      config_differences(stored, mine, "stored in ensemble.toml") +
                      "): use another --out, or delete the folder");
}

bool member_finished(const fs::path& dir, int k) { return fs::exists(member_dir(dir, k) / "summary.json"); }

fs::path self_executable() { return fs::read_symlink("/proc/self/exe"); }

EnsembleResult run_ensemble(const SimConfig& base, const fs::path& dir, const EnsembleOptions& opts) {
  if (opts.runs < 1) throw ConfigError("--runs: must be at least 1");
  const auto t0 = Clock::now();
  const MpiWorld& world = opts.world;

  // Rank 0 owns the folder's identity; every rank learns whether it may go on.
  std::string refusal;
  if (world.rank == 0) {
    try {
      ensure_directory(dir);
      if (!world.active) lock_directory(dir);
      check_or_store_base(base, dir);
    } catch (const std::exception& e) {
      refusal = e.what();
    }
  }
  if (!mpi_all_ok(refusal.empty())) {
    if (!refusal.empty()) throw ConfigError(refusal);
    throw ConfigError(dir.string() + ": refused by rank 0 (see its message)");
  }

  // This rank's share: members k with k % size == rank (static round robin), minus the finished ones.
  EnsembleResult result;
  std::vector<int> todo;
  int mine = 0;
  for (int k = world.rank; k < opts.runs; k += world.size) {
    ++mine;
    if (member_finished(dir, k))
      ++result.reused;
    else
      todo.push_back(k);
  }
  int jobs = opts.jobs > 0 ? opts.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (world.active) jobs = 1;  // one member per rank at a time: start one rank per core
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));
  std::string label = opts.label;
  if (world.active) label += (label.empty() ? "" : " ") + std::string("rank ") + std::to_string(world.rank);
  ProgressLine progress(label, mine, result.reused, jobs, opts.quiet);

  std::string failure;
  try {
    if (world.active) {
      run_in_process(base, dir, todo, opts, progress);
    } else {
      run_local(base, dir, todo, jobs, opts, progress);
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (!mpi_all_ok(failure.empty())) {
    if (!failure.empty()) throw RunError(failure);
    throw RunError("a member failed on another rank (see its message); rerun to resume");
  }
  result.computed = static_cast<int>(todo.size());

  if (opts.merge && world.rank == 0) {
    std::vector<fs::path> dirs;
    for (int k = 0; k < opts.runs; ++k) {
      if (!member_finished(dir, k)) throw RunError(member_name(k) + ": not finished after the ensemble ran");
      dirs.push_back(member_dir(dir, k));
    }
    analysis::merge_members(dirs, dir / "merged");
  }
  result.members = opts.runs;
  result.wall_seconds = seconds_between(t0, Clock::now());
  return result;
}

}  // namespace dem
