// Owns: CoarseGrainObserver, the analysis stage as a RunObserver: builds the grid at recording start,
// accumulates every sample (timed, for the sampling overhead), writes fields.h5, tables/ and its summary
// keys at the end, and checkpoints its sums exactly. Not here: the sums or fields themselves.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/cg_accumulators.hpp"
#include "analysis/derived_fields.hpp"
#include "core/config.hpp"
#include "run/run_observer.hpp"

namespace dem::analysis {

constexpr int kDischargeBatches = 10;  // [1] batches of the recorded time for discharge_rate_se of one run

FieldParams field_params(const SimConfig& cfg);

// Standard error of the discharge rate from batch means: the recorded steps [start, end) cut into
// `batches` equal spans, the rate of each span, sd / sqrt(batches). NaN for fewer than two batches.
double discharge_rate_batch_se(const std::vector<int64_t>& exit_steps, int64_t start, int64_t end, double dt,
                               int batches);

class CoarseGrainObserver final : public RunObserver {
 public:
  explicit CoarseGrainObserver(const SimConfig& cfg) : cfg_(cfg) {}
  void on_recording_start(const Simulation& sim) override;
  void on_sample(const SampleView& view) override;
  void on_finish(const Simulation& sim, const std::filesystem::path& out_dir, const RunSummary& run,
                 nlohmann::json& added) override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  std::string state_name() const override { return "analysis observer state"; }
  template <class V>
  void walk(V& v);

  const CgAccumulators& accumulators() const { return acc_; }
  double sample_seconds() const { return sample_seconds_; }

 private:
  SimConfig cfg_;
  CgAccumulators acc_;
  bool started_ = false;
  int64_t start_step_ = 0;      // step count when recording started
  double sample_seconds_ = 0;   // wall time spent inside on_sample [s]
};

}  // namespace dem::analysis
