// Owns: writing a .vtp frame at the sample steps as they come, walls.vtp when the recording starts, the frame
// list's checkpoint blob, and snapshots.pvd and snapshot.csv at the end. Not here: the .vtp layout (vtp.cpp),
// the sampling cadence (Simulation::set_sampler), Fig. 1's picture (python/silodem/figures.py).
#include "run/snapshot.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/csv.hpp"
#include "core/io.hpp"
#include "run/checkpoint.hpp"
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

// Blob: magic | start step | open step | next_at | frame count | (step, time) per frame, little-endian.
namespace {
constexpr char kSnapMagic[8] = {'S', 'D', 'S', 'N', 'A', 'P', 'S', '1'};
}

std::string SnapshotObserver::save_state() const {
  std::string out(kSnapMagic, sizeof kSnapMagic);
  auto put = [&out](const auto& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(start_step_);
  put(open_step_);
  put(next_at_);
  put(static_cast<uint64_t>(frames_.size()));
  for (const Frame& f : frames_) put(f.step), put(f.time);
  return out;
}

void SnapshotObserver::load_state(std::string_view blob) {
  std::size_t pos = sizeof kSnapMagic;
  auto bad = [](const char* why) { throw CheckpointError(std::string("snapshot observer state: ") + why); };
  if (blob.size() < pos || std::memcmp(blob.data(), kSnapMagic, sizeof kSnapMagic) != 0)
    bad("not a silodem snapshot checkpoint blob");
  auto get = [&](auto& v) {
    if (blob.size() - pos < sizeof v) bad("truncated");
    std::memcpy(&v, blob.data() + pos, sizeof v);
    pos += sizeof v;
  };
  get(start_step_);
  get(open_step_);
  get(next_at_);
  uint64_t n = 0;
  get(n);
  if (n > (blob.size() - pos) / (sizeof(int64_t) + sizeof(double))) bad("frame count exceeds the blob");
  frames_.resize(n);
  for (Frame& f : frames_) get(f.step), get(f.time);
  if (pos != blob.size()) bad("trailing bytes");
}

void SnapshotObserver::on_finish(const Simulation& sim, const fs::path& out_dir, nlohmann::json& summary) {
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
  summary["snapshots"] = frames_.size();
}

std::unique_ptr<RunObserver> make_snapshot_observer(const SimConfig& cfg) {
  if (cfg.output_snapshot_every <= 0) return nullptr;
  return std::make_unique<SnapshotObserver>(cfg);
}

}  // namespace dem
