// Owns: the build facts (generated core/build_info.hpp) and the machine and invocation facts.
// Not here: where they are written.
#include "core/provenance.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>

// SILODEM_BUILD_*: compile definitions CMake sets on this file at configure time (CMakeLists.txt).
#ifndef SILODEM_BUILD_VERSION
#define SILODEM_BUILD_VERSION "unknown"
#define SILODEM_BUILD_GIT_COMMIT "unknown"
#define SILODEM_BUILD_COMPILER "unknown"
#define SILODEM_BUILD_FLAGS "unknown"
#define SILODEM_BUILD_TYPE "unknown"
#endif

namespace dem {
namespace {

std::string& invocation_line() {
  static std::string s;
  return s;
}
std::string& invocation_start() {
  static std::string s;
  return s;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info{SILODEM_BUILD_VERSION, SILODEM_BUILD_GIT_COMMIT, SILODEM_BUILD_COMPILER,
                              SILODEM_BUILD_FLAGS, SILODEM_BUILD_TYPE};
  return info;
}

std::string version_text() {
  const BuildInfo& b = build_info();
  return "silodem " + b.version + "\ncommit " + b.git_commit + "\ncompiler " + b.compiler + "\nflags " + b.flags +
         "\nbuild type " + b.build_type + "\n";
}

void record_invocation(int argc, const char* const* argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  invocation_line() = s;
  invocation_start() = utc_now();
}

std::string command_line() { return invocation_line(); }
std::string started_utc() { return invocation_start().empty() ? utc_now() : invocation_start(); }

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(" \t"));
        return v;
      }
    }
  }
  return "unknown";
}

std::string os_kernel() {
  utsname u{};
  if (::uname(&u) != 0) return "unknown";
  return std::string(u.sysname) + " " + u.release;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::vector<std::pair<std::string, std::string>> provenance_fields() {
  const BuildInfo& b = build_info();
  return {{"version", b.version},       {"git_commit", b.git_commit}, {"compiler", b.compiler},
          {"compiler_flags", b.flags},  {"build_type", b.build_type}, {"cpu_model", cpu_model()},
          {"os_kernel", os_kernel()},   {"host", host_name()},        {"started_utc", started_utc()},
          {"command_line", command_line()}};
}

std::vector<std::pair<std::string, std::string>> build_fields() {
  const BuildInfo& b = build_info();
  return {{"silodem_version", b.version}, {"git_commit", b.git_commit}, {"compiler", b.compiler}};
}

}  // namespace dem
