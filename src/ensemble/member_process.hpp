// Owns: a member as a child process: `silodem run` on its folder (its log, its own process group, dying with the
// scheduler), and the tail of its log for a failure message. Not here: when members start (local_scheduler.cpp).
#pragma once
#include <sys/types.h>

#include <filesystem>
#include <string>

#include "ensemble/ensemble.hpp"

namespace dem::ensemble_detail {

// Starts `silodem run input.toml --out tmp` (or `silodem run --resume tmp`) with stdout and stderr in its
// log.txt; a chain's block (`chain_block`) with `--final-state tmp/final_state.bin`. The child dies with the
// scheduler (PR_SET_PDEATHSIG), so a killed ensemble leaves no orphan writing into its folder. Throws RunError
// when it cannot fork.
pid_t spawn_member(const SelfExecutable& exe, const std::filesystem::path& dir, int k, bool resume, bool chain_block);
// The last ~600 characters of a member's log, or "(no log)".
std::string tail_of_log(const std::filesystem::path& log);

}  // namespace dem::ensemble_detail
