// Owns: silodem's error taxonomy: every exception type a command can end with, and the exit status each
// maps to (exit_status_of). Not here: printing them (cli/common.cpp), raising them (everywhere).
#pragma once
#include <exception>
#include <stdexcept>
#include <string>

namespace dem {

// Exit statuses of every silodem command.
constexpr int kExitOk = 0;
constexpr int kExitRunFailure = 1;  // a failure during the run or while writing outputs
constexpr int kExitBadInput = 2;    // bad config, command line or file: nothing was written
constexpr int kExitStopped = 3;     // --stop-at-step reached: checkpoint written, resumable
constexpr int kExitSignalBase = 128;  // stopped by signal s (checkpoint written): 128 + s

// Bad input: the message names the key or file and the reason. Exit status 2.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Saved state that cannot be used: a checkpoint (corrupt, truncated, another config or version) or any piece
// inside it (the run's progress, the grains, an observer's state), all read by core/state_io.hpp. Exit status 2.
struct CheckpointError : ConfigError {
  using ConfigError::ConfigError;
};

// A failure during the run (fill never settled, insertion impossible, physics guard). Exit status 1.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// No free spot for a re-inserted grain within insertion.max_attempts. Exit status 1.
struct InsertionError : RunError {
  using RunError::RunError;
};

// The run stopped on request (SIGINT/SIGTERM or --stop-at-step) after writing a checkpoint.
// Exit status 128 + signal, or 3 for --stop-at-step.
struct Interrupted : RunError {
  Interrupted(const std::string& what, int sig) : RunError(what), signal(sig) {}
  int signal;  // SIGINT, SIGTERM, or 0 for stop_at_step
};

// An output that could not be written (full disk, unwritable directory). Exit status 1.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Figures could not be rendered (the plotting tool failed or is missing). Exit status 1.
struct FigureError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The exit status for an exception escaping a command; std::invalid_argument (a bad value the standard
// library or a parser refused) is bad input.
inline int exit_status_of(const std::exception& e) {
  if (const auto* i = dynamic_cast<const Interrupted*>(&e)) return i->signal ? kExitSignalBase + i->signal : kExitStopped;
  if (dynamic_cast<const ConfigError*>(&e) || dynamic_cast<const std::invalid_argument*>(&e)) return kExitBadInput;
  return kExitRunFailure;
}

}  // namespace dem
