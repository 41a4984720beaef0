// Owns: one member's whole run (fill and settle, or start from a settled pile; open, transient, recorded steps; its
// outputs), and a shared pile's fill. Not here: the time step (simulation.cpp), who shares a pile (ensemble/piles.hpp).
#pragma once
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "run/run_observer.hpp"
#include "run/run_summary.hpp"

namespace dem {

struct CheckpointData;

struct RunOptions {
  bool quiet = false;  // no progress lines (ensemble members)
  const CheckpointData* resume = nullptr;  // continue from this checkpoint (already checked against cfg)
  bool checkpoints = true;  // write out_dir/checkpoint.bin per run.checkpoint_every, and on a stop
  int64_t stop_at_step = -1;  // >= 0: checkpoint at the first checkpoint-grid step >= this, then Interrupted
  // Non-empty: the run's end state is written there as a checkpoint before its summary.json (a study chain's
  // next block starts from it, ensemble/chain_blocks.hpp).
  std::filesystem::path final_state;
};

// Checkpoints are taken only at multiples of this many steps, and at each of them every run (resumed or not)
// forces a neighbour rebuild, so a resumed run sorts and sums exactly as an uninterrupted one. At ~1 ms per
// step for N = 1e4 a stop signal is answered within ~1 s; the forced rebuilds add ~1 per 1000 steps to
// the skin rule's (about one per 100-200 steps). Changing it changes every run's trajectory in the last bits.
constexpr int64_t kCheckpointGridSteps = 1000;  // [steps]
constexpr double kCheckpointWallSeconds = 600.0;  // [s] interval when run.checkpoint_every = 0

// A run folder's plain outputs (beside checkpoint.hpp's kCheckpointFileName and run_summary.hpp's kSummaryFileName).
inline constexpr const char* kRunConfigFileName = "config.toml";    // the resolved config, written first
inline constexpr const char* kDischargeFileName = "discharge.csv";  // one row per exit

// Runs cfg into out_dir (created); returns its summary (out_dir/summary.json holds it and the keys the observers
// add). Throws RunError / OutputError, and Interrupted after writing a checkpoint on SIGINT/SIGTERM (when a
// StopSignalScope is alive).
RunSummary run_member(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
                      std::vector<std::unique_ptr<RunObserver>> observers);

// A study's shared fill (ensemble/piles.cpp): the fill phase of run_member for cfg, with its checkpoints in
// work_dir/checkpoint.bin (resumable: opts.resume), its guards and stop requests (Interrupted), then the settled
// pile (checkpoint.hpp settled_pile) written atomically to pile_file and work_dir's checkpoint removed. Returns the
// pile's progress (fill_steps, wall_fill, neighbor_builds, resumes). Throws RunError / OutputError / Interrupted.
struct RunProgressState;
RunProgressState fill_pile(const SimConfig& cfg, const std::filesystem::path& work_dir,
                           const std::filesystem::path& pile_file, const RunOptions& opts);

// Settles the fill under gravity (orifice closed) until the mean kinetic energy per grain is below
// fill.ke_threshold (after at least fill.min_steps). Returns the steps taken; throws RunError.
int64_t settle_fill(Simulation& sim, bool quiet);

}  // namespace dem
