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

}  // namespace

void run_local(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo, int jobs,
               const EnsembleOptions& opts, ProgressLine& progress) {
  const SelfExecutable exe = self_executable();  // before the first member: see ensemble.hpp
  struct Running {
    int k;
    Clock::time_point t0;
    bool resumed;  // from a checkpoint of its own (a start from a pile is not: failing there is a failure)
  };
  std::map<pid_t, Running> running;
  std::vector<int> queue(todo);  // front = next
  // The next member that can start: a chain's block waits for the block before it (chain_blocks.hpp).
  const auto next_ready = [&] {
    return std::find_if(queue.begin(), queue.end(), [&](int k) {
      const int prev = chain_predecessor(k, opts.chains);
      return prev < 0 || member_finished(dir, prev);
    });
  };
  std::string failure;
  const StopSignalScope signals;
  bool forwarded = false;
  while (!queue.empty() || !running.empty()) {
    while (failure.empty() && !pending_stop_signal() && !queue.empty() && static_cast<int>(running.size()) < jobs) {
      const auto ready = next_ready();
      if (ready == queue.end()) break;
      const int k = *ready;
      queue.erase(ready);
      const bool resume = resumable(base, dir, k, opts.chains);
      bool from_pile = false;
      try {
        from_pile = !resume && start_member(base, dir, k, opts).has_value();
      } catch (const std::exception& e) {  // a pile it cannot start from: no new member starts, running ones finish
        failure = member_name(k) + ": " + e.what();
        break;
      }
      running[spawn_member(exe, dir, k, resume || from_pile, opts.chains > 0)] = {k, Clock::now(), resume};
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
      publish_member(dir, k, opts.chains);
      progress.member_finished(std::chrono::duration<double>(Clock::now() - r.t0).count());
    } else if (pending_stop_signal()) {
      // Stopped on request: its checkpoint (if any) stays in member-NNN.tmp for the rerun.
    } else if (r.resumed) {
      // A checkpoint that cannot be continued (format change, corruption): start the member afresh.
      std::fprintf(stderr, "ensemble: %s: resuming its checkpoint failed; starting it again (log %s)\n",
                   member_name(k).c_str(), member_log(dir, k).string().c_str());
      drop_member_checkpoint(dir, k);
      queue.insert(queue.begin(), k);
    } else if (failure.empty()) {
      failure = failure_report(k, status, dir);
    }
    progress.print(static_cast<int>(running.size()), true);
  }
  if (!failure.empty()) throw RunError(failure);
  if (const int sig = pending_stop_signal()) throw RunError(stopped_by_signal(sig));
}

}  // namespace dem::ensemble_detail
