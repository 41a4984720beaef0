// Owns: the ensemble's API: an ensemble of independent members of one config (seeds, scheduling on local processes
// or MPI ranks, atomic member folders, resume, the final merge call). Not here: its parts (ensemble.cpp's run_ensemble,
// member_folder.*, ensemble_identity.*, member_process.*, ensemble_progress.*, local_scheduler.cpp,
// rank_scheduler.cpp), one member's run (run_driver.cpp), the merge itself (analysis/ensemble_merge.hpp).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "run/run_observer.hpp"

namespace dem {

struct EnsembleOptions {
  int runs = 1;           // members 0 .. runs-1
  int jobs = 0;           // members at a time on this machine (per MPI rank); 0: one per core
  bool quiet = false;     // no progress lines
  bool merge = true;      // merge into DIR/merged at the end
  std::string label;      // prefix of progress lines (the study's case name)
  MpiWorld world;         // this process's place in an mpirun job (the caller passes mpi_world())
  ObserverFactory observers;  // a member's observers when it runs in this process (MPI ranks)
  // Shared fills (a study's, ensemble/piles.hpp): member k starts from the finished pile member_piles[k] in
  // piles_dir instead of filling its own ("" or k past the end: its own fill, fill_source "own").
  std::filesystem::path piles_dir;
  std::vector<std::string> member_piles;
  // A study's chains (ensemble/chain_blocks.hpp): 0, independent members; C > 0, member k is block k / C of chain
  // k % C, with chain c's config (member_config(base, c)), started from the end of block k - C when k >= C.
  int chains = 0;
};

struct EnsembleResult {
  int members = 0;        // finished members merged
  int computed = 0;       // members run by this call (on this rank)
  int reused = 0;         // members found finished and not recomputed
  double wall_seconds = 0.0;
};

// Member k's config: base with run.seed = member_seed(base seed, k) and run.threads = 1.
SimConfig member_config(const SimConfig& base, int k);
// "member-007"
std::string member_name(int k);
// Throws ConfigError (naming the keys that differ) if dir holds an ensemble of a config other than base, or of
// another protocol (chains: EnsembleOptions::chains).
void check_ensemble_config(const SimConfig& base, const std::filesystem::path& dir, int chains = 0);
// A member is finished iff DIR/member-NNN/summary.json exists (it is renamed into place complete).
bool member_finished(const std::filesystem::path& dir, int k);

// Runs the missing members of the ensemble in `dir` and merges all `runs` of them into dir/merged.
// The base config is stored in dir/ensemble.toml; a rerun with a different config is refused
// (ConfigError), so resumed members always belong to the same ensemble. Under mpirun (when built with
// MPI) members are spread over the ranks round robin by index and rank 0 merges. Throws RunError when
// a member fails (its log stays in dir/member-NNN.tmp/log.txt).
EnsembleResult run_ensemble(const SimConfig& base, const std::filesystem::path& dir, const EnsembleOptions& opts);

// How members are started (`silodem run` child processes): `path` executes the running silodem image even after
// its file was replaced or deleted (a rebuild while a study runs); `name` is the file's path, read now (before
// any such rebuild), for the members' argv[0] (their summary.json command_line).
struct SelfExecutable {
  std::filesystem::path path;
  std::string name;
};
SelfExecutable self_executable();

}  // namespace dem
