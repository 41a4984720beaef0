// Owns: checkpoint encoding, decoding with bounds and consistency checks, atomic file I/O, restore.
// Not here: the checkpoint schedule, signals and phases (run_driver.cpp), observers' blobs (analysis/).
#include "run/checkpoint.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <type_traits>

#include "sim/guards.hpp"
#include "core/io.hpp"

namespace dem {

static_assert(std::endian::native == std::endian::little, "the checkpoint format is little-endian");

const char* phase_name(RunPhase p) {
  switch (p) {
    case RunPhase::kFill: return "fill";
    case RunPhase::kTransient: return "transient";
    case RunPhase::kRecorded: return "recorded";
  }
  return "?";
}

uint64_t fnv1a64(std::string_view bytes, uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

uint64_t config_hash(const SimConfig& cfg) { return fnv1a64(cfg.to_toml()); }

namespace {

constexpr uint64_t kMaxParticles = 100'000'000;  // = particles.count's upper bound in config.cpp

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_string(std::string_view s) {
    put<uint64_t>(s.size());
    out_.append(s);
  }
  template <class Vec>
  void put_array(const Vec& a) {
    put<uint8_t>(sizeof(typename Vec::value_type));
    put<uint64_t>(a.size());
    out_.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(typename Vec::value_type));
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Reads fields in order; every read is bounds-checked and a failure names the field.
class Reader {
 public:
  Reader(std::string_view b, const std::string& source) : b_(b), source_(source) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError(source_ + ": corrupt checkpoint: " + what);
  }
  template <class T>
  T get(const char* field) {
    T v;
    if (b_.size() - pos_ < sizeof v) fail(std::string("ends inside ") + field);
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string get_string(const char* field) {
    const uint64_t n = get<uint64_t>(field);
    if (n > b_.size() - pos_) fail(std::string(field) + " length exceeds the file");
    std::string s(b_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  template <class Vec>
  void get_array(Vec& a, const char* field) {
    using T = typename Vec::value_type;
    const auto elem = get<uint8_t>(field);
    if (elem != sizeof(T))
      fail(std::string(field) + " has " + std::to_string(elem) + "-byte elements, expected " +
           std::to_string(sizeof(T)) + " (another silodem version?)");
    const uint64_t n = get<uint64_t>(field);
    if (n > (b_.size() - pos_) / sizeof(T)) fail(std::string(field) + " length exceeds the file");
    a.resize(n);
    if (n) std::memcpy(a.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  std::string_view b_;
  std::size_t pos_ = 0;
  const std::string& source_;
};

template <class T>
T read_le(std::string_view b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

}  // namespace

std::string encode_checkpoint(const CheckpointData& c) {
  Writer w;
  w.bytes().append(kCheckpointMagic);
  w.put<uint32_t>(kCheckpointFormatVersion);
  w.put<uint32_t>(0);
  w.put<uint64_t>(0);  // payload size, patched below
  w.put_string(c.config_toml);
  w.put<uint64_t>(c.config_hash);
  w.put_string(c.kernel);
  w.put<int64_t>(c.threads);
  const RunProgressState& g = c.progress;
  w.put<uint8_t>(static_cast<uint8_t>(g.phase));
  w.put<int64_t>(g.phase_steps);
  w.put<int64_t>(g.fill_steps);
  w.put<uint64_t>(g.exits_before_recording);
  w.put<double>(g.domain_top);
  w.put<double>(g.wall_fill);
  w.put<double>(g.wall_transient);
  w.put<double>(g.wall_recorded);
  w.put<int64_t>(g.neighbor_builds);
  w.put<int64_t>(c.step);
  w.put<uint8_t>(c.orifice_open ? 1 : 0);
  w.put<int64_t>(c.open_step);
  w.put<double>(c.band_lo);
  for (uint64_t s : c.rng) w.put<uint64_t>(s);
  // for_each_array only reads here; it is non-const because resize/permute share it.
  auto& p = const_cast<ParticleArrays&>(c.particles);
  uint32_t arrays = 0;
  p.for_each_array([&arrays](const auto&) { ++arrays; });
  w.put<uint64_t>(p.size());
  w.put<uint32_t>(arrays);
  p.for_each_array([&w](const auto& a) { w.put_array(a); });
  w.put<uint64_t>(c.exits.size());
  for (const ExitEvent& e : c.exits) {
    w.put<int64_t>(e.step);
    w.put<int32_t>(e.id);
    w.put<double>(e.mass);
  }
  w.put<uint64_t>(c.observer_states.size());
  for (const auto& s : c.observer_states) w.put_string(s);
  std::string& out = w.bytes();
  const uint64_t payload = out.size() - kCheckpointHeaderBytes;
  std::memcpy(out.data() + 16, &payload, sizeof payload);
  const uint64_t sum = fnv1a64(out);
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return out;
}

CheckpointData decode_checkpoint(std::string_view b, const std::string& source) {
  auto refuse = [&source](const std::string& why) { throw CheckpointError(source + ": " + why); };
  if (b.size() < kCheckpointMagic.size() || b.substr(0, kCheckpointMagic.size()) != kCheckpointMagic)
    refuse("not a silodem checkpoint (bad magic bytes)");
  if (b.size() < kCheckpointHeaderBytes) refuse("truncated checkpoint (" + std::to_string(b.size()) + " bytes)");
  const auto version = read_le<uint32_t>(b, 8);
  if (version != kCheckpointFormatVersion)
    refuse("checkpoint format version " + std::to_string(version) + ", this silodem reads version " +
           std::to_string(kCheckpointFormatVersion) + " (written by another silodem version)");
  const auto payload = read_le<uint64_t>(b, 16);
  const uint64_t body = b.size() - kCheckpointHeaderBytes;
  if (body < kCheckpointTrailerBytes || payload != body - kCheckpointTrailerBytes) {
    if (body < kCheckpointTrailerBytes || payload > body - kCheckpointTrailerBytes)
      refuse("truncated checkpoint (" + std::to_string(b.size()) + " bytes, header says " +
             std::to_string(payload + kCheckpointHeaderBytes + kCheckpointTrailerBytes) + ")");
    refuse("checkpoint has trailing bytes after its checksum");
  }
  const std::size_t sum_at = b.size() - kCheckpointTrailerBytes;
  if (fnv1a64(b.substr(0, sum_at)) != read_le<uint64_t>(b, sum_at))
    refuse("checkpoint checksum mismatch (the file is corrupt)");

  Reader r(b.substr(kCheckpointHeaderBytes, payload), source);
  CheckpointData c;
  c.config_toml = r.get_string("config");
  c.config_hash = r.get<uint64_t>("config hash");
  if (fnv1a64(c.config_toml) != c.config_hash) r.fail("config hash does not match the stored config");
  c.kernel = r.get_string("kernel");
  c.threads = r.get<int64_t>("threads");
  RunProgressState& g = c.progress;
  const auto phase = r.get<uint8_t>("phase");
  if (phase > static_cast<uint8_t>(RunPhase::kRecorded)) r.fail("unknown phase " + std::to_string(phase));
  g.phase = static_cast<RunPhase>(phase);
  g.phase_steps = r.get<int64_t>("phase steps");
  g.fill_steps = r.get<int64_t>("fill steps");
  g.exits_before_recording = r.get<uint64_t>("exits before recording");
  g.domain_top = r.get<double>("domain top");
  g.wall_fill = r.get<double>("wall seconds");
  g.wall_transient = r.get<double>("wall seconds");
  g.wall_recorded = r.get<double>("wall seconds");
  g.neighbor_builds = r.get<int64_t>("neighbour builds");
  c.step = r.get<int64_t>("step");
  c.orifice_open = r.get<uint8_t>("orifice state") != 0;
  c.open_step = r.get<int64_t>("open step");
  c.band_lo = r.get<double>("band");
  for (auto& s : c.rng) s = r.get<uint64_t>("rng state");
  const auto n = r.get<uint64_t>("particle count");
  if (n == 0 || n > kMaxParticles) r.fail("particle count " + std::to_string(n) + " out of range");
  const auto arrays = r.get<uint32_t>("array count");
  ParticleArrays& p = c.particles;
  uint32_t expected = 0;
  p.for_each_array([&expected](const auto&) { ++expected; });
  if (arrays != expected)
    r.fail("holds " + std::to_string(arrays) + " particle arrays, this silodem has " + std::to_string(expected) +
           " (another silodem version?)");
  int k = 0;
  p.for_each_array([&](auto& a) {
    const std::string field = "particle array " + std::to_string(k++);
    r.get_array(a, field.c_str());
    if (a.size() != n) r.fail(field + " has " + std::to_string(a.size()) + " entries, expected " + std::to_string(n));
  });
  const auto n_exits = r.get<uint64_t>("exit count");
  constexpr std::size_t kExitBytes = sizeof(int64_t) + sizeof(int32_t) + sizeof(double);
  if (n_exits > payload / kExitBytes) r.fail("exit count exceeds the file");
  c.exits.resize(n_exits);
  for (ExitEvent& e : c.exits) {
    e.step = r.get<int64_t>("exit step");
    e.id = r.get<int32_t>("exit id");
    e.mass = r.get<double>("exit mass");
  }
  const auto n_obs = r.get<uint64_t>("observer count");
  if (n_obs > payload / sizeof(uint64_t)) r.fail("observer count exceeds the file");
  c.observer_states.resize(n_obs);
  for (auto& s : c.observer_states) s = r.get_string("observer state");
  if (!r.done()) r.fail("unread bytes after the last field");

  // Consistency: what the engine indexes with must be in range; what it divides by must be positive.
  if (c.threads < 1) r.fail("threads < 1");
  if (c.step < 0 || g.phase_steps < 0 || g.fill_steps < 0 || c.open_step < 0 || c.open_step > c.step)
    r.fail("negative or inconsistent step counters");
  if (c.orifice_open != (g.phase != RunPhase::kFill)) r.fail("orifice state does not match the phase");
  if (g.exits_before_recording > c.exits.size()) r.fail("exits before recording exceed the exits");
  std::vector<uint8_t> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int32_t id = p.id[i];
    if (id < 0 || static_cast<uint64_t>(id) >= n || seen[id]) r.fail("grain ids are not a permutation of 0..N-1");
    seen[id] = 1;
    if (!(p.radius[i] > 0.0) || !(p.mass[i] > 0.0) || !std::isfinite(p.inv_mass[i]) ||
        !std::isfinite(p.inv_inertia[i]))
      r.fail("grain " + std::to_string(id) + " has a non-positive radius or mass");
  }
  for (const ExitEvent& e : c.exits)
    if (e.id < 0 || static_cast<uint64_t>(e.id) >= n || e.step > c.step) r.fail("an exit event is out of range");
  return c;
}

std::filesystem::path checkpoint_path(const std::filesystem::path& dir_or_file) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir_or_file, ec)) return dir_or_file;
  return dir_or_file / kCheckpointFileName;
}

void write_checkpoint(const std::filesystem::path& file, const CheckpointData& c) {
  write_file_atomic(file, encode_checkpoint(c));
}

CheckpointData read_checkpoint(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw CheckpointError(file.string() + ": no checkpoint to resume from (missing)");
  return decode_checkpoint(read_file<CheckpointError>(file, "checkpoint"), file.string());
}

void check_checkpoint_config(const CheckpointData& c, const SimConfig& cfg, const std::string& source) {
  const std::string now = cfg.to_toml();
  if (fnv1a64(now) == c.config_hash && now == c.config_toml) return;
  const std::string diff = config_differences(c.config_toml, now, "checkpoint");
  throw CheckpointError(source + ": checkpoint was written for a different config: " +
                        (diff.empty() ? std::string("config hash differs") : diff));
}

CheckpointData capture_checkpoint(const Simulation& sim) {
  CheckpointData c;
  c.config_toml = sim.config().to_toml();
  c.config_hash = fnv1a64(c.config_toml);
  c.kernel = std::string(sim.kernel().name);
  c.threads = sim.config().run_threads;
  c.step = sim.step_count();
  c.orifice_open = sim.geometry().orifice_open;
  c.open_step = sim.open_step();
  c.band_lo = sim.band_lo();
  c.rng = const_cast<Simulation&>(sim).rng().state();  // rng() is non-const only because it draws
  c.particles = sim.particles();
  c.exits = sim.exits();
  return c;
}

Simulation restore_simulation(const SimConfig& cfg, const CheckpointData& c, const std::string& source) {
  auto refuse = [&source](const std::string& why) { throw CheckpointError(source + ": " + why); };
  const ParticleArrays& p = c.particles;
  if (static_cast<int64_t>(p.size()) != cfg.particles_count)
    refuse("holds " + std::to_string(p.size()) + " grains, particles.count is " + std::to_string(cfg.particles_count));
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(2.0 * p.radius[i] >= cfg.particles_diameter_min && 2.0 * p.radius[i] <= cfg.particles_diameter_max))
      refuse("grain " + std::to_string(p.id[i]) + " has a diameter outside particles.diameter_min..max");
  // The highest a grain can start from: every grain in one column of fill boxes, or the band top.
  const double top_bound = static_cast<double>(cfg.particles_count) * (cfg.particles_diameter_max + cfg.fill_lattice_gap) +
                           cfg.insertion_band_gap + cfg.insertion_band_height;
  if (!(c.progress.domain_top > 0.0 && c.progress.domain_top <= top_bound) || !std::isfinite(c.band_lo) ||
      std::fabs(c.band_lo) > top_bound)
    refuse("domain top or insertion band out of range for this config");
  Simulation sim(cfg, p);
  sim.restore_counters(c.step, c.orifice_open, c.open_step, c.band_lo, c.exits);
  sim.rng().set_state(c.rng);
  // Positions and velocities the engine can step: finite, inside the silo, no blow-up (overlaps need the
  // neighbour list, which the first step builds; the guards check them from then on).
  if (auto v = check_physics(sim, c.progress.domain_top)) refuse("the saved state fails a physics guard: " + v->message());
  return sim;
}

}  // namespace dem
