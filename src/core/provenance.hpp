// Owns: what made a result: the build (version, git commit, compiler and flags, fixed at configure time)
// and the machine and invocation (CPU model, OS kernel, host, UTC start time, command line).
// Not here: writing them (run_driver's summary.json, analysis/fields_h5's root attributes).
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace dem {

struct BuildInfo {
  std::string version;     // the project version (CMake project())
  std::string git_commit;  // `git rev-parse HEAD` at configure time (+ "-dirty"), "unknown" outside a clone
  std::string compiler;    // id and version, e.g. "GNU 12.2.0"
  std::string flags;       // CMAKE_CXX_FLAGS and those of the build type
  std::string build_type;  // Release, Debug, ...
};
const BuildInfo& build_info();

// `silodem --version`: the first line "silodem <version>", then commit, compiler, flags.
std::string version_text();

// Called once by main: the command line and the UTC time the process started.
void record_invocation(int argc, const char* const* argv);
std::string command_line();  // the arguments joined by spaces (empty before record_invocation)
std::string started_utc();   // ISO 8601, e.g. "2026-12-15T20:13:09Z"

std::string cpu_model();  // /proc/cpuinfo's "model name", "unknown" when unreadable
std::string os_kernel();  // uname: "Linux 6.1.0-18-amd64"
std::string host_name();

// What summary.json carries, in order: version, git_commit, compiler, compiler_flags, build_type, cpu_model,
// os_kernel, host, started_utc, command_line (the run adds kernel and threads itself).
std::vector<std::pair<std::string, std::string>> provenance_fields();
// The build-stable part fields.h5 carries (identical sums from the same build give identical bytes):
// silodem_version, git_commit, compiler (the run adds its contact kernel).
std::vector<std::pair<std::string, std::string>> build_fields();

}  // namespace dem
