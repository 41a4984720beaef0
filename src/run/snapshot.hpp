// Owns: SnapshotObserver: VTK snapshots of the recorded steps (snapshots/snap-SSSSSSSSS.vtp, S the step the
// frame was taken after, written when taken, plus the snapshots.pvd time series and walls.vtp, ParaView-readable)
// and snapshot.csv, the final state for the Fig. 1 picture; its checkpointed state (cadence and the frames on disk).
// Not here: rendering the picture (python/silodem/figures/maps.py), the run (run_driver.cpp).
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
  void on_finish(const Simulation& sim, const std::filesystem::path& out_dir, const RunSummary& run,
                 nlohmann::json& added) override;
  void save_state(StateWriter& w) const override;
  void load_state(StateReader& r) override;
  std::string state_name() const override { return "snapshot observer state"; }
  template <class V>
  void walk(V& v);

 private:
  struct Frame {   // one frame on disk
    int64_t step;  // the step it was taken after (its file name)
    double time;   // since the orifice opened [sqrt(d/g)]
  };
  void write_frame(const ParticleArrays& p, int64_t step);
  static void write_walls(const Simulation& sim, const std::filesystem::path& dir);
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

// "walls.vtp", beside snapshots.pvd: the silo's walls up to the top of the insertion band (walls_vtp, vtp.hpp).
inline constexpr const char* kWallsFileName = "walls.vtp";

}  // namespace dem
