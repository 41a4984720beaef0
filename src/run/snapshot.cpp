// Owns: writing a .vtp frame at the sample steps as they come, walls.vtp when the recording starts, the frame
// list's checkpointed state, and snapshots.pvd and snapshot.csv at the end. Not here: the .vtp layout (vtp.cpp),
// the sampling cadence (Simulation::set_sampler), Fig. 1's picture (python/silodem/figures/maps.py).
#include "run/snapshot.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/csv.hpp"
#include "core/io.hpp"
#include "run/vtp.hpp"

namespace dem {
namespace fs = std::filesystem;

constexpr int kSnapshotCsvDigits = 8;  // significant digits of snapshot.csv (Fig. 1: disks to scale)

SnapshotObserver::SnapshotObserver(const SimConfig& cfg) : every_(cfg.output_snapshot_every), dt_(cfg.time_dt) {}

std::string snapshot_frame_name(int64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "snap-%09lld.vtp", static_cast<long long>(step));
  return name;
}

void SnapshotObserver::on_start(const fs::path& out_dir) { out_dir_ = out_dir; }

void SnapshotObserver::on_recording_start(const Simulation& sim) {
  start_step_ = sim.step_count();
  open_step_ = sim.open_step();
  next_at_ = every_;  // snapshots after every_, 2 every_, ... recorded steps (the last at the end)
  frames_.clear();
  if (every_ > 0) write_walls(sim, out_dir_);
}

// The walls as they are from the opening on (orifice open), up to the top of the insertion band (where
// exited grains come back in).
void SnapshotObserver::write_walls(const Simulation& sim, const fs::path& dir) {
  const SiloGeometry& g = sim.geometry();
  const double top = sim.band_lo() + sim.config().insertion_band_height;
  ensure_directory(dir);
  write_file_atomic(dir / kWallsFileName, walls_vtp(g.width, g.orifice_width, top, g.hopper_angle));
}

void SnapshotObserver::write_frame(const ParticleArrays& p, int64_t step) {
  const double time = static_cast<double>(step - open_step_) * dt_;
  ensure_directory(out_dir_ / "snapshots");
  write_file_atomic(out_dir_ / "snapshots" / snapshot_frame_name(step), particles_vtp(p, time, step));
  frames_.push_back({step, time});
}

// Snapshots fall on sample steps (analysis.sample_every): the first sample at or after each multiple of
// output.snapshot_every recorded steps. v.step is the number of steps done, the state is after the last.
void SnapshotObserver::on_sample(const SampleView& v) {
  if (every_ <= 0) return;
  const int64_t recorded = v.step - start_step_;
  if (recorded < next_at_) return;
  write_frame(v.particles, v.step);
  while (next_at_ <= recorded) next_at_ += every_;
}

// The checkpointed state (core/state_io.hpp): the cadence and the frames already on disk.
template <class V>
void SnapshotObserver::walk(V& v) {
  v.value("start step", start_step_);
  v.value("open step", open_step_);
  v.value("next snapshot", next_at_);
  v.list("frame", frames_, sizeof(int64_t) + sizeof(double), [&v](Frame& f) {
    v.value("frame step", f.step);
    v.value("frame time", f.time);
  });
  if constexpr (V::kLoading) {
    if (start_step_ < 0 || open_step_ < 0 || open_step_ > start_step_ || next_at_ < 0)
      v.fail("negative or inconsistent steps");
    for (const Frame& f : frames_)
      if (f.step < start_step_ || !std::isfinite(f.time)) v.fail("a frame is out of range");
  }
}

void SnapshotObserver::save_state(StateWriter& w) const { w.piece("snapshots", *this); }
void SnapshotObserver::load_state(StateReader& r) { walk(r); }

void SnapshotObserver::on_finish(const Simulation& sim, const fs::path& out_dir, const RunSummary& /*run*/,
                                 nlohmann::json& added) {
  if (every_ <= 0) return;
  ensure_directory(out_dir / "snapshots");
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const Frame& f : frames_)  // written when taken (write_frame), this session or an earlier one
    pvd << "<DataSet timestep=\"" << f.time << "\" part=\"0\" file=\"snapshots/" << snapshot_frame_name(f.step)
        << "\"/>\n";
  pvd << "</Collection>\n</VTKFile>\n";
  write_file_atomic(out_dir / "snapshots.pvd", pvd.str());
  // walls.vtp is written when the recording starts; a run resumed in its recorded phase from a checkpoint of
  // a binary that did not write it gets it here (the same bytes: geometry and band are in the checkpoint).
  if (!fs::exists(out_dir / kWallsFileName)) write_walls(sim, out_dir);
  // The final state at full precision for Fig. 1 (disks to scale, reinserted grains marked).
  const ParticleArrays& p = sim.particles();
  CsvWriter csv({"x", "y", "r", "reinserted"}, kSnapshotCsvDigits);
  for (std::size_t i = 0; i < p.size(); ++i) csv.row({p.x[i], p.y[i], p.radius[i], static_cast<double>(p.reinserted[i])});
  write_file_atomic(out_dir / "snapshot.csv", csv.str());
  added["snapshots"] = frames_.size();
}

std::unique_ptr<RunObserver> make_snapshot_observer(const SimConfig& cfg) {
  if (cfg.output_snapshot_every <= 0) return nullptr;
  return std::make_unique<SnapshotObserver>(cfg);
}

}  // namespace dem
