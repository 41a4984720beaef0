// Owns: finding Python and the silodem package, and running its modules as child processes.
// Not here: what the modules draw or write (python/silodem/), fork/exec (core/child_process).
#include "ensemble/python_tools.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/child_process.hpp"
#include "core/errors.hpp"

#ifndef SILODEM_PYTHON_SOURCE_DIR
#define SILODEM_PYTHON_SOURCE_DIR ""
#endif
#ifndef SILODEM_PYTHON_INSTALL_DIR
#define SILODEM_PYTHON_INSTALL_DIR ""
#endif

namespace dem {
namespace fs = std::filesystem;
namespace {

constexpr const char* kDebianPython = "/usr/bin/python3";
constexpr int kExecFailed = 127;  // spawn_child's child exits 127 when exec fails

bool executable(const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p); }

bool holds_package(const std::string& dir) {
  return !dir.empty() && fs::exists(fs::path(dir) / "silodem" / "__init__.py");
}

std::string on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream s(path ? path : "");
  std::string dir;
  while (std::getline(s, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (executable(p)) return p.string();
  }
  return "";
}

std::string command_of(const PythonSetup& py, const std::string& module, const std::vector<std::string>& args) {
  std::string s = py.interpreter + " -m " + module;
  for (const auto& a : args) s += " " + a;
  return s;
}

}  // namespace

PythonSetup find_python() {
  PythonSetup p;
  if (const char* env = std::getenv("SILODEM_PYTHON"); env && *env) {
    p.interpreter = env;
    p.why = "interpreter from SILODEM_PYTHON";
  } else if (executable(kDebianPython)) {
    p.interpreter = kDebianPython;
    p.why = "Debian's interpreter";
  } else {
    p.interpreter = on_path("python3");
    p.why = "python3 on PATH";
  }
  if (const char* env = std::getenv("SILODEM_PYTHONPATH"); env && *env) {
    p.package_dir = env;
    p.why += ", package from SILODEM_PYTHONPATH";
  } else if (holds_package(SILODEM_PYTHON_SOURCE_DIR)) {
    p.package_dir = SILODEM_PYTHON_SOURCE_DIR;
    p.why += ", package from the source tree";
  } else if (holds_package(SILODEM_PYTHON_INSTALL_DIR)) {
    p.package_dir = SILODEM_PYTHON_INSTALL_DIR;
    p.why += ", package from the install location";
  } else {
    p.why += ", package from the interpreter's sys.path";
  }
  return p;
}

int run_python_module(const std::string& module, const std::vector<std::string>& args) {
  const PythonSetup py = find_python();
  if (py.interpreter.empty())
    throw FigureError("no Python interpreter: neither " + std::string(kDebianPython) +
                      " nor python3 on PATH (install Debian's python3 and python3-matplotlib, or set SILODEM_PYTHON)");
  if (!executable(py.interpreter))
    throw FigureError("cannot run the Python interpreter " + py.interpreter + " (" + py.why +
                      "): install Debian's python3 and python3-matplotlib, or set SILODEM_PYTHON");
  ChildSpec spec;
  spec.exe = py.interpreter;
  spec.args = {"-m", module};
  spec.args.insert(spec.args.end(), args.begin(), args.end());
  std::string pythonpath = py.package_dir;
  if (const char* old = std::getenv("PYTHONPATH"); old && *old)
    pythonpath += (pythonpath.empty() ? "" : ":") + std::string(old);
  if (!pythonpath.empty()) spec.env.emplace_back("PYTHONPATH", pythonpath);
  spec.env.emplace_back("MPLBACKEND", "Agg");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = spawn_child(spec);
  if (pid < 0) throw FigureError("cannot fork " + command_of(py, module, args));
  const int code = wait_child(pid);
  if (code == kExecFailed) throw FigureError("cannot exec " + command_of(py, module, args) + " (" + py.why + ")");
  return code;
}

namespace {

void run_tool(const char* what, const std::string& module, const std::vector<std::string>& args) {
  const int code = run_python_module(module, args);
  if (code == kExitOk) return;
  const PythonSetup py = find_python();
  const std::string cmd = command_of(py, module, args);
  if (code == kExitBadInput) throw ConfigError(std::string(what) + ": `" + cmd + "` refused the folder (message above)");
  throw FigureError(std::string(what) + ": `" + cmd + "` failed with exit status " + std::to_string(code) + " (" +
                    py.why + (py.package_dir.empty() ? "" : ": " + py.package_dir) +
                    "; message above; SILODEM_PYTHON and SILODEM_PYTHONPATH override)");
}

}  // namespace

void render_figures(const fs::path& study_dir) { run_tool("figures", "silodem.figures", {study_dir.string()}); }

void write_report(const fs::path& study_dir, const fs::path& out) {
  std::vector<std::string> args = {study_dir.string()};
  if (!out.empty()) args.insert(args.end(), {"--out", out.string()});
  run_tool("report", "silodem.report", args);
}

}  // namespace dem
