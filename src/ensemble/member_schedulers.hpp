// Owns: the two ways an ensemble runs its members: local child processes (local_scheduler.cpp) and, on an MPI
// rank, one at a time in this process (rank_scheduler.cpp). Not here: which members (ensemble.cpp), the merge.
#pragma once
#include <filesystem>
#include <vector>

#include "core/config.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/ensemble_progress.hpp"

namespace dem::ensemble_detail {

// Members `todo` as `silodem run` child processes, up to `jobs` at a time; on a failure no new member starts and
// running ones finish (then RunError). SIGINT/SIGTERM are forwarded to the running members (each checkpoints and
// stops), then RunError: a rerun resumes them.
void run_local(const SimConfig& base, const std::filesystem::path& dir, const std::vector<int>& todo, int jobs,
               const EnsembleOptions& opts, ProgressLine& progress);

// Members `todo` one at a time in this MPI rank's process, through the same input.toml and checkpoints as a child
// process would use. Throws RunError when one fails or a stop signal arrives.
void run_in_process(const SimConfig& base, const std::filesystem::path& dir, const std::vector<int>& todo,
                    const EnsembleOptions& opts, ProgressLine& progress);

}  // namespace dem::ensemble_detail
