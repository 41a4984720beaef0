// Owns: run_in_process, an MPI rank's members one at a time in this process (a rank is already an isolated
// process), with the launcher's death and stop signals. Not here: MPI itself (ensemble_mpi.cpp), member folders.
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "ensemble/chain_blocks.hpp"
#include "ensemble/member_folder.hpp"
#include "ensemble/member_schedulers.hpp"
#include "run/run_driver.hpp"
#include "run/signals.hpp"

namespace dem::ensemble_detail {
namespace fs = std::filesystem;

// Goes through the same input.toml as a child process would, so both paths run the identical config, and
// continues a member from its checkpoint exactly as a local rerun does. SIGINT/SIGTERM (mpirun forwards them to
// the ranks) make the running member checkpoint and stop. A rank whose launcher dies gets SIGTERM
// (PR_SET_PDEATHSIG), checkpoints, and exits without the collectives it could no longer complete.
void run_in_process(const SimConfig& base, const fs::path& dir, const std::vector<int>& todo,
                    const EnsembleOptions& eopts, ProgressLine& progress) {
  using Clock = std::chrono::steady_clock;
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
    if (resumable(base, dir, k, eopts.chains)) {
      try {
        ck = read_checkpoint(tmp / kCheckpointFileName);
      } catch (const CheckpointError& e) {  // as run_local: a checkpoint that cannot be continued restarts it
        std::fprintf(stderr, "ensemble: %s: %s; starting it again\n", member_name(k).c_str(), e.what());
      }
    }
    if (!ck) ck = start_member(base, dir, k, eopts);
    const SimConfig cfg = load_config((tmp / kMemberInputFileName).string());
    RunOptions opts;
    opts.quiet = true;
    opts.resume = ck ? &*ck : nullptr;
    if (eopts.chains > 0) opts.final_state = tmp / kFinalStateFileName;
    try {
      run_member(cfg, tmp, opts, observers(cfg));
    } catch (const Interrupted& e) {
      if (::getppid() != launcher) {  // orphaned: nobody to report to, and MPI collectives would hang
        std::fprintf(stderr, "ensemble: %s: %s; the launcher is gone, exiting\n", member_name(k).c_str(), e.what());
        std::_Exit(128 + SIGTERM);
      }
      throw RunError(member_name(k) + ": " + e.what() + "; rerun the same command to continue");
    }
    publish_member(dir, k, eopts.chains);
    progress.member_finished(std::chrono::duration<double>(Clock::now() - t0).count());
    progress.print(0, true);
  }
  if (const int sig = pending_stop_signal()) throw RunError(stopped_by_signal(sig));
}

}  // namespace dem::ensemble_detail
