// Owns: SnapshotObserver: VTK snapshots of the recorded steps (snapshots/snap-SSSSSSSSS.vtp, S the step the
// frame was taken after, written when taken, plus the snapshots.pvd time series, ParaView-readable) and
// snapshot.csv, the final state for the Fig. 1 picture; its checkpointed state (cadence and the frames on disk).
// Not here: rendering the picture (python/silodem/figures.py), the run (run_driver.cpp).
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
  void on_start(const std::filesystem::path& out_dir) override;
  void on_recording_start(const Simulation& sim) override;
  void on_sample(const SampleView& v) override;
  void on_finish(const Simulation& sim, const std::filesystem::path& out_dir, nlohmann::json& summary) override;
  std::string save_state() const override;
  void load_state(std::string_view blob) override;  // CheckpointError on a malformed blob

 private:
  struct Frame {   // one frame on disk
    int64_t step;  // the step it was taken after (its file name)
    double time;   // since the orifice opened [sqrt(d/g)]
  };
  void write_frame(const ParticleArrays& p, int64_t step);
  int64_t every_;  // output.snapshot_every [steps]
  double dt_;
  std::filesystem::path out_dir_;
  int64_t start_step_ = 0, open_step_ = 0, next_at_ = 0;
  std::vector<Frame> frames_;
};

// "snap-000116000.vtp": the frame taken after step 116000.
std::string snapshot_frame_name(int64_t step);

// The observer for cfg when output.snapshot_every > 0, else nullptr.
std::unique_ptr<RunObserver> make_snapshot_observer(const SimConfig& cfg);

// One frame as VTK XML PolyData (ASCII): points (x, y, 0), vertices, radius, velocity, id, reinserted.
std::string vtp_text(const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& r,
                     const std::vector<float>& vx, const std::vector<float>& vy, const std::vector<int32_t>& id,
                     const std::vector<uint8_t>& reinserted);

}  // namespace dem
