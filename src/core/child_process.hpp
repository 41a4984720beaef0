// Owns: starting and waiting for a child process (ensemble members, the figure renderer): argv, a log file
// for its stdout and stderr, working directory, extra environment, death with the parent. Not here: what runs.
#pragma once
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace dem {

struct ChildSpec {
  std::filesystem::path exe;                  // absolute path of the program
  std::vector<std::string> args;              // argv[1..]
  std::string argv0;                          // argv[0]; empty: exe
  std::filesystem::path log;                  // stdout + stderr go here (relative to cwd when cwd is set)
  bool append_log = false;                    // append (a resumed member) instead of truncating
  std::filesystem::path cwd;                  // empty: the parent's
  std::vector<std::pair<std::string, std::string>> env;  // set on top of the parent's environment
  bool die_with_parent = true;                // PR_SET_PDEATHSIG SIGKILL: no orphan outlives a killed parent
  bool own_process_group = false;             // setpgid(0, 0): terminal signals reach the parent only
};

// Forks and execs `spec`; returns the child's pid, or -1 when fork fails (the caller names what it started).
// A child that cannot chdir exits 126, one that cannot exec 127.
pid_t spawn_child(const ChildSpec& spec);

// Blocks until `pid` ends; returns its exit status, or 128 + signal when a signal ended it.
int wait_child(pid_t pid);

// The exit status encoded by waitpid's `status` (as wait_child returns it).
int exit_status_from_wait(int status);

}  // namespace dem
