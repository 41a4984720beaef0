// Owns: spawn_member and tail_of_log (member_process.hpp), self_executable (ensemble.hpp).
// Not here: the child-process mechanics (core/child_process.cpp), scheduling.
#include "ensemble/member_process.hpp"

#include <vector>

#include "core/child_process.hpp"
#include "core/errors.hpp"
#include "core/io.hpp"
#include "ensemble/chain_blocks.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/member_folder.hpp"

namespace dem {
namespace fs = std::filesystem;

// Not the file it was started from (read_symlink): a rebuild replaces that file while a study runs, and the path
// then reads ".../silodem (deleted)" and cannot be run (exit 127). /proc/self/exe, opened in the forked child,
// is the running image itself, so every member of an ensemble or a study runs the binary that started it.
SelfExecutable self_executable() {
  std::error_code ec;
  const std::string name = fs::read_symlink("/proc/self/exe", ec).string();
  return {"/proc/self/exe", ec || name.empty() ? std::string("silodem") : name};
}

namespace ensemble_detail {

constexpr std::size_t kLogTailChars = 600;  // of a failed member's log, in the ensemble's error message

pid_t spawn_member(const SelfExecutable& exe, const fs::path& dir, int k, bool resume, bool chain_block) {
  const fs::path tmp = member_tmp(dir, k);
  ChildSpec spec;
  spec.exe = exe.path;
  spec.argv0 = exe.name;
  spec.args = resume ? std::vector<std::string>{"run", "--resume", tmp.string()}
                     : std::vector<std::string>{"run", (tmp / kMemberInputFileName).string(), "--out", tmp.string()};
  if (chain_block) spec.args.insert(spec.args.end(), {"--final-state", (tmp / kFinalStateFileName).string()});
  spec.log = member_log(dir, k);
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
    if (s.size() > kLogTailChars) s = "..." + s.substr(s.size() - kLogTailChars);
    return s;
  } catch (const std::exception&) {
    return "(no log)";
  }
}

}  // namespace ensemble_detail
}  // namespace dem
