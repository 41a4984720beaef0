// Owns: one member's whole run: fill and settle, open, transient, recorded steps, and its outputs
// (config.toml, discharge.csv, summary.json, plus the observers'). Not here: the time step (simulation.cpp).
#pragma once
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "config.hpp"
#include "run_observer.hpp"

namespace dem {

// A failure during the run (fill never settled, insertion impossible, physics guard). Exit status 1.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  bool quiet = false;  // no progress lines (ensemble members)
};

// Runs cfg into out_dir (created); returns summary.json's content. Throws RunError / OutputError.
nlohmann::json run_member(const SimConfig& cfg, const std::filesystem::path& out_dir, const RunOptions& opts,
                          std::vector<std::unique_ptr<RunObserver>> observers);

// Settles the fill under gravity (orifice closed) until the mean kinetic energy per grain is below
// fill.ke_threshold (after at least fill.min_steps). Returns the steps taken; throws RunError.
int64_t settle_fill(Simulation& sim, bool quiet);

// The observers every run gets by default (the analysis stage); defined beside them.
std::vector<std::unique_ptr<RunObserver>> default_observers(const SimConfig& cfg);

}  // namespace dem
