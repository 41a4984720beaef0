// Owns: capturing snapshots at the sample steps and writing .vtp/.pvd and snapshot.csv.
// Not here: the sampling cadence (Simulation::set_sampler), Fig. 1's picture (study_figures.cpp).
#include "run/snapshot.hpp"

#include <cstdio>
#include <sstream>

#include "core/csv.hpp"
#include "core/io.hpp"

namespace dem {
namespace fs = std::filesystem;

constexpr int kSnapshotCsvDigits = 8;  // significant digits of snapshot.csv (Fig. 1: disks to scale)

SnapshotObserver::SnapshotObserver(const SimConfig& cfg) : every_(cfg.output_snapshot_every), dt_(cfg.time_dt) {}

void SnapshotObserver::on_recording_start(const Simulation& sim) {
  start_step_ = sim.step_count();
  open_step_ = sim.open_step();
  next_at_ = every_;  // snapshots after every_, 2 every_, ... recorded steps (the last at the end)
}

void SnapshotObserver::capture(const ParticleArrays& p, int64_t step) {
  Frame f;
  f.step = step;
  f.time = static_cast<double>(step - open_step_) * dt_;
  const std::size_t n = p.size();
  f.x.resize(n), f.y.resize(n), f.r.resize(n), f.vx.resize(n), f.vy.resize(n), f.id.resize(n), f.reinserted.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    f.x[i] = static_cast<float>(p.x[i]);
    f.y[i] = static_cast<float>(p.y[i]);
    f.r[i] = static_cast<float>(p.radius[i]);
    f.vx[i] = static_cast<float>(p.vx[i]);
    f.vy[i] = static_cast<float>(p.vy[i]);
    f.id[i] = p.id[i];
    f.reinserted[i] = p.reinserted[i];
  }
  frames_.push_back(std::move(f));
}

// Snapshots fall on sample steps (analysis.sample_every): the first sample at or after each multiple of
// output.snapshot_every recorded steps.
void SnapshotObserver::on_sample(const SampleView& v) {
  if (every_ <= 0) return;
  const int64_t recorded = v.step + 1 - start_step_;
  if (recorded < next_at_) return;
  capture(v.particles, v.step + 1);
  while (next_at_ <= recorded) next_at_ += every_;
}

std::string vtp_text(const std::vector<float>& x, const std::vector<float>& y, const std::vector<float>& r,
                     const std::vector<float>& vx, const std::vector<float>& vy, const std::vector<int32_t>& id,
                     const std::vector<uint8_t>& reinserted) {
  const std::size_t n = x.size();
  std::ostringstream s;
  s.precision(7);
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
    << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    << "<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << x[i] << ' ' << y[i] << " 0\n";
  s << "</DataArray>\n</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << r[i] << '\n';
  s << "</DataArray>\n<DataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << vx[i] << ' ' << vy[i] << " 0\n";
  s << "</DataArray>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << id[i] << '\n';
  s << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"reinserted\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << static_cast<int>(reinserted[i]) << '\n';
  s << "</DataArray>\n</PointData>\n<Verts>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << i << '\n';
  s << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) s << i + 1 << '\n';
  s << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return s.str();
}

void SnapshotObserver::on_finish(const Simulation& sim, const fs::path& out_dir, nlohmann::json& summary) {
  if (every_ <= 0) return;
  ensure_directory(out_dir / "snapshots");
  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const Frame& f : frames_) {
    char name[64];
    std::snprintf(name, sizeof name, "snap-%09lld.vtp", static_cast<long long>(f.step));
    write_file_atomic(out_dir / "snapshots" / name, vtp_text(f.x, f.y, f.r, f.vx, f.vy, f.id, f.reinserted));
    pvd << "<DataSet timestep=\"" << f.time << "\" part=\"0\" file=\"snapshots/" << name << "\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  write_file_atomic(out_dir / "snapshots.pvd", pvd.str());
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
