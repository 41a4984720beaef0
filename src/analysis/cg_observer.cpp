// Owns: the observer's life cycle (grid at recording start, timed sampling, outputs, checkpointed state).
// Not here: accumulation or derivation arithmetic.
#include "analysis/cg_observer.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "analysis/paper_quantities.hpp"
#include "analysis/run_outputs.hpp"
#include "core/particle_sizes.hpp"

namespace dem::analysis {

FieldParams field_params(const SimConfig& cfg) {
  FieldParams p;
  p.diameter = mean_diameter(cfg);  // the number mean d of the distribution (= 1 in model units by default)
  p.density = cfg.particles_density;
  p.gravity = cfg.time_gravity;
  p.min_samples = cfg.analysis_min_samples;
  return p;
}

double discharge_rate_batch_se(const std::vector<int64_t>& exit_steps, int64_t start, int64_t end, double dt,
                               int batches) {
  if (batches < 2 || end <= start) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> counts(batches, 0.0);
  const double span = static_cast<double>(end - start) / batches;  // [steps]
  for (int64_t s : exit_steps) {
    if (s < start || s >= end) continue;
    const int k = std::min(batches - 1, static_cast<int>(static_cast<double>(s - start) / span));
    counts[k] += 1.0;
  }
  std::vector<double> rates;
  for (double c : counts) rates.push_back(c / (span * dt));
  return mean_se(rates).se;
}

void CoarseGrainObserver::on_recording_start(const Simulation& sim) {
  // y_max = 0: the top of the pile when recording starts, ignoring grains in the insertion band (they are
  // falling onto the pile, not part of it).
  double y_top = cfg_.analysis_y_max;
  if (y_top <= 0.0) {
    const auto& p = sim.particles();
    const bool open = sim.geometry().orifice_open;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!open || p.y[i] < sim.band_lo()) y_top = std::max(y_top, p.y[i] + p.radius[i]);
  }
  acc_.reset(BinGrid::make(cfg_.analysis_bin_width, cfg_.silo_width, cfg_.silo_orifice_width, cfg_.silo_exit_depth,
                           y_top, cfg_.silo_hopper_angle));
  started_ = true;
  start_step_ = sim.step_count();
  sample_seconds_ = 0.0;
}

void CoarseGrainObserver::on_sample(const SampleView& view) {
  if (!started_) return;
  const auto t0 = std::chrono::steady_clock::now();
  acc_.add_sample(view.particles, view.pair_contacts, view.wall_contacts);
  sample_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void CoarseGrainObserver::on_finish(const Simulation& sim, const std::filesystem::path& out_dir,
                                    const RunSummary& run, nlohmann::json& added) {
  if (!started_) return;
  StoredFields st;
  st.acc = acc_;
  st.params = field_params(cfg_);
  st.config_toml = cfg_.to_toml();
  st.kernel = run.kernel;
  st.members = 1;
  write_analysis_outputs(out_dir, st);
  std::vector<int64_t> steps;
  for (const ExitEvent& e : sim.exits()) steps.push_back(e.step);
  const double se = discharge_rate_batch_se(steps, start_step_, sim.step_count(), cfg_.time_dt, kDischargeBatches);
  added["discharge_rate_se"] = std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr);
  const double recorded = run.wall_seconds.recorded;
  added["sampling_overhead"] = recorded > 0 ? nlohmann::json(sample_seconds_ / recorded) : nlohmann::json(nullptr);
  added["analysis"] = {{"samples", acc_.samples},
                         {"sample_seconds", sample_seconds_},
                         {"bin_width", acc_.grid.w},
                         {"bins", {{"nx", acc_.grid.nx}, {"ny", acc_.grid.ny}}},
                         {"y_top", acc_.grid.y_centre(acc_.grid.ny - 1)},
                         {"discharge_rate_se_method", "batch means over " + std::to_string(kDischargeBatches) +
                                                          " equal spans of the recorded steps"}};
}

// The checkpointed state (core/state_io.hpp); the sums only once the recording has started. A loaded grid must
// be the one this config builds (same bin width, columns, geometry and lowest row; rows follow the pile).
template <class V>
void CoarseGrainObserver::walk(V& v) {
  v.flag("recording started", started_);
  v.value("recording start step", start_step_);
  v.value("sampling seconds", sample_seconds_);
  if (started_) v.piece("accumulators", acc_);
  if constexpr (V::kLoading) {
    if (!started_) acc_ = CgAccumulators{};
    if (start_step_ < 0 || !(sample_seconds_ >= 0.0) || !std::isfinite(sample_seconds_))
      v.fail("negative or non-finite counters");
    if (started_ && !BinGrid::make(cfg_.analysis_bin_width, cfg_.silo_width, cfg_.silo_orifice_width,
                                   cfg_.silo_exit_depth, 0.0, cfg_.silo_hopper_angle)
                         .compatible(acc_.grid))  // compatible() ignores the rows (y_top 0 here)
      v.fail("its grid is not the one this config builds");
  }
}

void CoarseGrainObserver::save_state(StateWriter& w) const { w.piece("analysis", *this); }
void CoarseGrainObserver::load_state(StateReader& r) { walk(r); }

}  // namespace dem::analysis
