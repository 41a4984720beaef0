// Owns: RunObserver, the seam through which the analysis stage (and anything else that watches a run)
// sees the recorded steps, adds to the outputs and joins checkpoints. Not here: any observer's logic.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "simulation.hpp"

namespace dem {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_recording_start(const Simulation&) {}
  virtual void on_sample(const SampleView&) {}
  // Writes this observer's outputs into out_dir (atomically) and adds its keys to summary.json.
  virtual void on_finish(const Simulation&, const std::filesystem::path& /*out_dir*/, nlohmann::json& /*summary*/) {}
  // Checkpoint support: everything needed to continue exactly.
  virtual std::string save_state() const { return {}; }
  virtual void load_state(std::string_view /*blob*/) {}
};

}  // namespace dem
