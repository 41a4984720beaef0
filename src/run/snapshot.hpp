// Owns: SnapshotObserver: VTK snapshots of the recorded steps (snapshots/snap-NNNNNNNNN.vtp plus the
// snapshots.pvd time series, ParaView-readable) and snapshot.csv, the final state for the Fig. 1 picture.
// Not here: rendering the picture (study_figures.cpp), the run (run_driver.cpp).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "run/run_observer.hpp"

namespace dem {

class SnapshotObserver : public RunObserver {
 public:
  explicit SnapshotObserver(const SimConfig& cfg);
  void on_recording_start(const Simulation& sim) override;
  void on_sample(const SampleView& v) override;
  void on_finish(const Simulation& sim, const std::filesystem::path& out_dir, nlohmann::json& summary) override;

 private:
  // Observers learn the output folder only at the end, so snapshots are kept compact (float) until then.
  struct Frame {
    int64_t step;
    double time;  // since the orifice opened [sqrt(d/g)]
    std::vector<float> x, y, r, vx, vy;
    std::vector<int32_t> id;
    std::vector<uint8_t> reinserted;
  };
  void capture(const ParticleArrays& p, int64_t step);
  int64_t every_;      // output.snapshot_every [steps]
  double dt_;
  int64_t start_step_ = 0, open_step_ = 0, next_at_ = 0;
  std::vector<Frame> frames_;
};

// The observer for cfg when output.snapshot_every > 0, else nullptr.
std::unique_ptr<RunObserver> make_snapshot_observer(const SimConfig& cfg);

// One frame as VTK XML PolyData (ASCII): points (x, y, 0), vertices, radius, velocity, id, reinserted.
std::string vtp_text(const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& r,
                     const std::vector<float>& vx, const std::vector<float>& vy, const std::vector<int32_t>& id,
                     const std::vector<uint8_t>& reinserted);

}  // namespace dem
