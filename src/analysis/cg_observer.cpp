// Owns: the observer's life cycle (grid at recording start, timed sampling, outputs, checkpoint blob).
// Not here: accumulation or derivation arithmetic.
#include "analysis/cg_observer.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "analysis/paper_quantities.hpp"
#include "analysis/run_outputs.hpp"

namespace dem::analysis {

FieldParams field_params(const SimConfig& cfg) {
  FieldParams p;
  p.diameter = 0.5 * (cfg.particles_diameter_min + cfg.particles_diameter_max);  // mean d (= 1 in model units)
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
                                    nlohmann::json& summary) {
  if (!started_) return;
  StoredFields st;
  st.acc = acc_;
  st.params = field_params(cfg_);
  st.config_toml = cfg_.to_toml();
  st.kernel = summary.contains("kernel") && summary["kernel"].is_string() ? summary["kernel"].get<std::string>() : "";
  st.members = 1;
  write_analysis_outputs(out_dir, st);
  std::vector<int64_t> steps;
  for (const ExitEvent& e : sim.exits()) steps.push_back(e.step);
  const double se = discharge_rate_batch_se(steps, start_step_, sim.step_count(), cfg_.time_dt, kDischargeBatches);
  summary["discharge_rate_se"] = std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr);
  double recorded = 0.0;
  if (summary.contains("wall_seconds") && summary["wall_seconds"].contains("recorded"))
    recorded = summary["wall_seconds"]["recorded"].get<double>();
  summary["sampling_overhead"] = recorded > 0 ? nlohmann::json(sample_seconds_ / recorded) : nlohmann::json(nullptr);
  summary["analysis"] = {{"samples", acc_.samples},
                         {"sample_seconds", sample_seconds_},
                         {"bin_width", acc_.grid.w},
                         {"bins", {{"nx", acc_.grid.nx}, {"ny", acc_.grid.ny}}},
                         {"y_top", acc_.grid.y_centre(acc_.grid.ny - 1)},
                         {"discharge_rate_se_method", "batch means over " + std::to_string(kDischargeBatches) +
                                                          " equal spans of the recorded steps"}};
}

namespace {
constexpr char kStateMagic[8] = {'S', 'D', 'C', 'G', 'O', 'B', 'S', '1'};
}

std::string CoarseGrainObserver::save_state() const {
  std::string out(kStateMagic, sizeof kStateMagic);
  const int64_t started = started_ ? 1 : 0;
  out.append(reinterpret_cast<const char*>(&started), sizeof started);
  out.append(reinterpret_cast<const char*>(&start_step_), sizeof start_step_);
  out.append(reinterpret_cast<const char*>(&sample_seconds_), sizeof sample_seconds_);
  if (started_) out += acc_.serialize();
  return out;
}

void CoarseGrainObserver::load_state(std::string_view blob) {
  constexpr std::size_t kHead = sizeof kStateMagic + 2 * sizeof(int64_t) + sizeof(double);
  if (blob.size() < kHead || std::memcmp(blob.data(), kStateMagic, sizeof kStateMagic) != 0)
    throw std::runtime_error("analysis observer state: not a silodem analysis checkpoint blob");
  int64_t started = 0;
  std::size_t pos = sizeof kStateMagic;
  std::memcpy(&started, blob.data() + pos, sizeof started);
  pos += sizeof started;
  std::memcpy(&start_step_, blob.data() + pos, sizeof start_step_);
  pos += sizeof start_step_;
  std::memcpy(&sample_seconds_, blob.data() + pos, sizeof sample_seconds_);
  pos += sizeof sample_seconds_;
  started_ = started != 0;
  if (started_) {
    acc_ = CgAccumulators::deserialize(blob.substr(pos));
    acc_.grid.hopper_angle = cfg_.silo_hopper_angle;  // the blob's grid holds no hopper: the config does
  }
  else acc_ = CgAccumulators{};
}

}  // namespace dem::analysis
