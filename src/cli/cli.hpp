// Owns: the registration functions of the silodem subcommands (one file each).
// Not here: what the commands do (run_driver, analysis, ensemble).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "kernels/contact_kernel.hpp"

namespace dem::cli {

// Each register_* adds a subcommand to `app` and stores in `action` the code to run when it is chosen.
using Action = std::function<int()>;
void register_run(CLI::App& app, Action& action);
void register_kernels(CLI::App& app, Action& action);
void register_ensemble(CLI::App& app, Action& action);
void register_study(CLI::App& app, Action& action);
void register_figures(CLI::App& app, Action& action);
void register_analyze(CLI::App& app, Action& action);
void register_report(CLI::App& app, Action& action);
void register_config(CLI::App& app, Action& action);

// The one way a command finishes its config: each --set in order, validation, then the kernel (a bad name
// fails here, before anything is written). Returns the kernel the command will run.
const KernelInfo& resolve_config(SimConfig& cfg, const std::vector<std::string>& sets);

// Runs `body`, mapping exceptions to exit codes (core/errors.hpp) with a message on stderr.
int guarded(const std::function<int()>& body);

}  // namespace dem::cli
