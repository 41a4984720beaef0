// Owns: run_ensemble, an ensemble's top level: claiming its folder, this rank's share of the members, which
// scheduler runs them, and the merge into DIR/merged. Not here: member folders (member_folder.cpp), the schedulers
// (local_scheduler.cpp, rank_scheduler.cpp), progress lines, the merge itself (analysis/ensemble_merge.hpp).
#include "ensemble/ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "analysis/ensemble_merge.hpp"
#include "core/errors.hpp"
#include "ensemble/ensemble_identity.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "ensemble/member_folder.hpp"
#include "ensemble/member_schedulers.hpp"

namespace dem {
namespace fs = std::filesystem;
using namespace ensemble_detail;
using Clock = std::chrono::steady_clock;

EnsembleResult run_ensemble(const SimConfig& base, const fs::path& dir, const EnsembleOptions& opts) {
  if (opts.runs < 1) throw ConfigError("--runs: must be at least 1");
  if (opts.chains < 0) throw ConfigError("study.chains: must be at least 1");
  const auto t0 = Clock::now();
  const MpiWorld& world = opts.world;

  // Rank 0 owns the folder's identity; every rank learns whether it may go on.
  all_ranks_agree<ConfigError>(failure_of(world.rank == 0, [&] { claim_ensemble_folder(base, dir, !world.active, opts.chains); }),
                               dir.string() + ": refused by rank 0 (see its message)");

  // This rank's share: members k with k % size == rank (static round robin), minus the finished ones; with chains
  // the blocks of chains c with c % size == rank (a chain's blocks run one after another on one rank).
  EnsembleResult result;
  std::vector<int> todo;
  int mine = 0;
  for (int k = 0; k < opts.runs; ++k) {
    if ((opts.chains > 0 ? k % opts.chains : k) % world.size != world.rank) continue;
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

  const std::string failure = failure_of(true, [&] {
    if (world.active)
      run_in_process(base, dir, todo, opts, progress);
    else
      run_local(base, dir, todo, jobs, opts, progress);
  });
  all_ranks_agree<RunError>(failure, "a member failed on another rank (see its message); rerun to resume");
  result.computed = static_cast<int>(todo.size());

  if (opts.merge && world.rank == 0) {
    std::vector<fs::path> dirs;
    for (int k = 0; k < opts.runs; ++k) {
      if (!member_finished(dir, k)) throw RunError(member_name(k) + ": not finished after the ensemble ran");
      dirs.push_back(member_dir(dir, k));
    }
    analysis::merge_members(dirs, dir / analysis::kMergedDirName);
  }
  result.members = opts.runs;
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace dem
