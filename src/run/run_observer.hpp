// Owns: RunObserver, the seam through which the analysis stage (and anything else that watches a run)
// sees the recorded steps, adds to the outputs and joins checkpoints. Not here: any observer's logic.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/state_io.hpp"
#include "run/run_summary.hpp"
#include "sim/simulation.hpp"

namespace dem {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Before the first step of every session (fresh or resumed): the run's output folder, so an observer can
  // write as it goes (its files then belong to its checkpointed state: see save_state).
  virtual void on_start(const std::filesystem::path& /*out_dir*/) {}
  virtual void on_recording_start(const Simulation&) {}
  virtual void on_sample(const SampleView&) {}
  // Writes this observer's outputs into out_dir (atomically) and puts its own keys for summary.json into `added`;
  // the run's own values are in `run` (summary.json holds both: run_summary.hpp summary_json).
  virtual void on_finish(const Simulation&, const std::filesystem::path& /*out_dir*/, const RunSummary& /*run*/,
                         nlohmann::json& /*added*/) {}
  // Checkpoint support: everything needed to continue exactly, including what it has already written (a
  // resumed run rewrites anything written after the checkpoint, byte for byte, from the same state). Each is
  // one line calling the observer's walk (core/state_io.hpp); load_state refuses with r.fail (CheckpointError).
  // state_name names the state in refusals ("<file>: corrupt checkpoint: <state_name>: <reason>").
  virtual void save_state(StateWriter&) const {}
  virtual void load_state(StateReader&) {}
  virtual std::string state_name() const { return "observer state"; }
};

// Makes the observers of one run from its config; the command line supplies the default list
// (cli/default_observers.hpp), so this layer never names the analysis stage.
using ObserverFactory = std::function<std::vector<std::unique_ptr<RunObserver>>(const SimConfig&)>;

}  // namespace dem
