// Owns: small helpers shared by the tests: configs for isolated contact experiments, running the CLI.
// Not here: assertions (each test file).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/config.hpp"
#include "engine/particles.hpp"
#include "kernels/contact_kernel.hpp"
#include "sim/simulation.hpp"
#include "support/emulated_kernels.hpp"

namespace dem::test {

// A closed box far larger than the particles, no gravity: isolated binary contacts.
inline SimConfig free_space_config() {
  SimConfig cfg;
  cfg.silo_width = 1000.0;
  cfg.silo_orifice_width = 0.0;
  cfg.time_gravity = 0.0;
  cfg.run_kernel = "scalar";
  return cfg;
}

struct CommandResult {
  int status;
  std::string output;  // stdout + stderr
};

// A shell command with its exit status and its output (stdout and stderr: the command must redirect 2>&1).
inline CommandResult run_shell(const std::string& cmd) {
  std::string out;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = ::pclose(pipe);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

inline CommandResult run_silodem(const std::string& args) {
  return run_shell(std::string(SILODEM_BINARY) + " " + args + " 2>&1");
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("silodem_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

// The registered kernel of that name, supported here or not (select_kernel refuses an unsupported one, so a
// test that skips on a CPU without the kernel's ISA looks it up with this). Throws for an unknown name.
inline const KernelInfo& kernel_named(std::string_view name) {
  for (const auto& k : available_kernels())
    if (k.name == name) return k;
  for (const auto& k : emulated_kernels())
    if (k.name == name) return k;
  throw std::logic_error("no kernel named " + std::string(name));
}

inline std::string source_path(const std::string& rel) { return std::string(SILODEM_SOURCE_DIR) + "/" + rel; }

}  // namespace dem::test
