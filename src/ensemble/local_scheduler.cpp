// Owns: run_local, the local scheduler: up to `jobs` member child processes at a time, their exits, failures,
// retries of a checkpoint that cannot be continued, and forwarding a stop signal. Not here: a member's folder
// (member_folder.cpp), starting its process (member_process.cpp).
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <thread>

#include "ensemble/chain_blocks.hpp"
#include "ensemble/member_folder.hpp"
#include "ensemble/member_process.hpp"
#include "ensemble/member_schedulers.hpp"
#include "core/child_process.hpp"
#include "run/signals.hpp"

namespace dem::ensemble_detail {
namespace fs = std::filesystem;
namespace {

constexpr int kPollMillis = 200;  // [ms] child polling period; only latency of the scheduler

using Clock = std::chrono::steady_clock;

// SIGINT/SIGTERM while members run (signals.hpp's flag): the scheduler forwards the signal to its members
// (each checkpoints and stops), waits for them, and exits; a rerun resumes from those checkpoints. Without
// this, Ctrl-C would kill the scheduler first and PR_SET_PDEATHSIG would kill the members before their
// checkpoint was written.

std::string failure_report(int k, int status, const fs::path& dir) {
  std::ostringstream s;
  s << member_name(k) << " failed ("
    << (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                          : "signal " + std::to_string(WTERMSIG(status)))
    << "); its log " << member_log(dir, k).string() << " ends:\n"
    << tail_of_log(member_log(dir, k));
  return s.str();
}

// One run_local call: the queue, the running members, the first failure. start_ready() fills the free jobs,
// reap(pid, status) handles one member's exit; run() alternates them until every member is done or stopped.
class LocalRun {
 public:
  LocalRun(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo, int jobs,
           const EnsembleOptions& opts, ProgressLine& progress)
      : base_(base), dir_(dir), jobs_(jobs), opts_(opts), progress_(progress), queue_(todo) {}

  void run() {
    const StopSignalScope signals;
    bool forwarded = false;
    while (!queue_.empty() || !running_.empty()) {
      start_ready();
      if (running_.empty()) break;
      if (pending_stop_signal() && !forwarded) {
        for (const auto& [pid, r] : running_) ::kill(pid, pending_stop_signal());
        forwarded = true;
      }
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(kPollMillis));
        progress_.print(static_cast<int>(running_.size()), false);
        continue;
      }
      if (pid < 0) throw RunError("waitpid failed while members were running");
      reap(pid, status);
    }
    if (!failure_.empty()) throw RunError(failure_);
    if (const int sig = pending_stop_signal()) throw RunError(stopped_by_signal(sig));
  }

 private:
  struct Running {
    int k;
    Clock::time_point t0;
    bool resumed;  // from a checkpoint of its own (a start from a pile is not: failing there is a failure)
  };

  // The next member that can start: a chain's block waits for the block before it (chain_blocks.hpp).
  std::vector<int>::iterator next_ready() {
    return std::find_if(queue_.begin(), queue_.end(), [&](int k) {
      const int prev = chain_predecessor(k, opts_.chains);
      return prev < 0 || member_finished(dir_, prev);
    });
  }

  // Starts members while a job is free, none has failed, no stop is pending and one is ready.
  void start_ready() {
    while (failure_.empty() && !pending_stop_signal() && !queue_.empty() && static_cast<int>(running_.size()) < jobs_) {
      const auto ready = next_ready();
      if (ready == queue_.end()) break;
      const int k = *ready;
      queue_.erase(ready);
      const bool resume = resumable(base_, dir_, k, opts_.chains);
      bool from_pile = false;
      try {
        from_pile = !resume && start_member(base_, dir_, k, opts_).has_value();
      } catch (const std::exception& e) {  // a pile it cannot start from: no new member starts, running ones finish
        failure_ = member_name(k) + ": " + e.what();
        break;
      }
      running_[spawn_member(exe_, dir_, k, resume || from_pile, opts_.chains > 0)] = {k, Clock::now(), resume};
      progress_.print(static_cast<int>(running_.size()), true);
    }
  }

  // One member's exit: published, left for the rerun (stopped), retried afresh (its checkpoint failed), or the
  // run's failure.
  void reap(pid_t pid, int status) {
    const auto it = running_.find(pid);
    if (it == running_.end()) return;
    const Running r = it->second;
    const int k = r.k;
    running_.erase(it);
    if (exit_status_from_wait(status) == 0) {
      publish_member(dir_, k, opts_.chains);
      progress_.member_finished(std::chrono::duration<double>(Clock::now() - r.t0).count());
    } else if (pending_stop_signal()) {
      // Stopped on request: its checkpoint (if any) stays in member-NNN.tmp for the rerun.
    } else if (r.resumed) {
      // A checkpoint that cannot be continued (format change, corruption): start the member afresh.
      std::fprintf(stderr, "ensemble: %s: resuming its checkpoint failed; starting it again (log %s)\n",
                   member_name(k).c_str(), member_log(dir_, k).string().c_str());
      drop_member_checkpoint(dir_, k);
      queue_.insert(queue_.begin(), k);
    } else if (failure_.empty()) {
      failure_ = failure_report(k, status, dir_);
    }
    progress_.print(static_cast<int>(running_.size()), true);
  }

  const SimConfig& base_;
  const fs::path& dir_;
  const int jobs_;
  const EnsembleOptions& opts_;
  ProgressLine& progress_;
  const SelfExecutable exe_ = self_executable();  // before the first member: see ensemble.hpp
  std::map<pid_t, Running> running_;
  std::vector<int> queue_;  // front = next
  std::string failure_;
};

}  // namespace

void run_local(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo, int jobs,
               const EnsembleOptions& opts, ProgressLine& progress) {
  LocalRun(base, dir, todo, jobs, opts, progress).run();
}

}  // namespace dem::ensemble_detail
