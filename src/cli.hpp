// Owns: the registration functions of the silodem subcommands (one file each) and the exit codes.
// Not here: what the commands do (run_driver, analysis, ensemble).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace dem::cli {

constexpr int kExitOk = 0;
constexpr int kExitRunFailure = 1;  // a failure during the run
constexpr int kExitBadInput = 2;    // bad config, command line or file

// Each register_* adds a subcommand to `app` and stores in `action` the code to run when it is chosen.
using Action = std::function<int()>;
void register_run(CLI::App& app, Action& action);
void register_kernels(CLI::App& app, Action& action);
void register_ensemble(CLI::App& app, Action& action);
void register_study(CLI::App& app, Action& action);
void register_figures(CLI::App& app, Action& action);
void register_analyze(CLI::App& app, Action& action);

// Runs `body`, mapping exceptions to exit codes with a message on stderr.
int guarded(const std::function<int()>& body);

}  // namespace dem::cli
