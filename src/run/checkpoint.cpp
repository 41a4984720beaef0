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

uint64_t config_hash(const SimConfig& cfg) { return fnv1a64(cfg.to_toml()); }

namespace {

constexpr uint64_t kMaxParticles = 100'000'000;  // = particles.count's upper bound in config.cpp

// The one description of the payload, in file order: encode_checkpoint writes it and decode_checkpoint reads
// it by walking this list (as ParticleArrays::for_each_array lists the particle arrays), so a field cannot be
// saved and forgotten on load. C is CheckpointData or const CheckpointData; V is Writer or Reader, each with
//   value(name, T&)   a trivially copyable value, its bytes       text(name, std::string&)  u64 length + bytes
//   flag(name, bool&) one byte, 0 or 1                             particles(ParticleArrays&) count + arrays
//   list(name, std::vector<E>&, min bytes per entry, each)        u64 count, then each(entry) per entry
template <class V, class C>
void walk_checkpoint(V& v, C& c) {
  v.text("config", c.config_toml);
  v.value("config hash", c.config_hash);
  v.text("kernel", c.kernel);
  v.value("threads", c.threads);
  auto& g = c.progress;
  v.value("phase", g.phase);
  v.value("phase steps", g.phase_steps);
  v.value("fill steps", g.fill_steps);
  v.value("exits before recording", g.exits_before_recording);
  v.value("domain top", g.domain_top);
  v.value("wall seconds", g.wall_fill);
  v.value("wall seconds", g.wall_transient);
  v.value("wall seconds", g.wall_recorded);
  v.value("neighbour builds", g.neighbor_builds);
  v.list("resume", g.resumes, sizeof(int64_t), [&v](auto& s) { v.value("resume step", s); });
  v.text("fill source", g.fill_source);
  g.clog.walk(v);
  v.value("step", c.step);
  v.flag("orifice state", c.orifice_open);
  v.value("open step", c.open_step);
  v.value("band", c.band_lo);
  v.value("rng state", c.rng);
  v.particles(c.particles);
  v.list("exit", c.exits, sizeof(int64_t) + sizeof(int32_t) + sizeof(double), [&v](auto& e) {
    v.value("exit step", e.step);
    v.value("exit id", e.id);
    v.value("exit mass", e.mass);
  });
  v.list("observer", c.observer_states, sizeof(uint64_t), [&v](auto& s) { v.text("observer state", s); });
}

class Writer {
 public:
  template <class T>
  void value(const char*, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const char* name, std::string_view s) {
    value<uint64_t>(name, s.size());
    out_.append(s);
  }
  void flag(const char* name, bool b) { value<uint8_t>(name, b ? 1 : 0); }
  void particles(const ParticleArrays& pc) {
    // for_each_array only reads here; it is non-const because resize/permute share it.
    auto& p = const_cast<ParticleArrays&>(pc);
    uint32_t arrays = 0;
    p.for_each_array([&arrays](const auto&) { ++arrays; });
    value<uint64_t>("particle count", p.size());
    value<uint32_t>("array count", arrays);
    p.for_each_array([this](const auto& a) {
      value<uint8_t>("element size", sizeof(typename std::decay_t<decltype(a)>::value_type));
      value<uint64_t>("length", a.size());
      out_.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(a[0]));
    });
  }
  template <class E, class Each>
  void list(const char* name, const std::vector<E>& entries, std::size_t, Each each) {
    value<uint64_t>(name, entries.size());
    for (const E& e : entries) each(e);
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
  void value(const char* field, T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (b_.size() - pos_ < sizeof v) fail(std::string("ends inside ") + field);
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  template <class T>
  T get(const char* field) {
    T v;
    value(field, v);
    return v;
  }
  void value(const char* field, RunPhase& p) {  // an enum: only its known values
    const auto raw = get<uint8_t>(field);
    if (raw > static_cast<uint8_t>(RunPhase::kRecorded)) fail("unknown phase " + std::to_string(raw));
    p = static_cast<RunPhase>(raw);
  }
  void text(const char* field, std::string& s) {
    const uint64_t n = get<uint64_t>(field);
    if (n > b_.size() - pos_) fail(std::string(field) + " length exceeds the file");
    s.assign(b_.substr(pos_, n));
    pos_ += n;
  }
  void flag(const char* field, bool& b) { b = get<uint8_t>(field) != 0; }
  void particles(ParticleArrays& p) {
    const auto n = get<uint64_t>("particle count");
    if (n == 0 || n > kMaxParticles) fail("particle count " + std::to_string(n) + " out of range");
    const auto arrays = get<uint32_t>("array count");
    uint32_t expected = 0;
    p.for_each_array([&expected](const auto&) { ++expected; });
    if (arrays != expected)
      fail("holds " + std::to_string(arrays) + " particle arrays, this silodem has " + std::to_string(expected) +
           " (another silodem version?)");
    int k = 0;
    p.for_each_array([&](auto& a) {
      const std::string field = "particle array " + std::to_string(k++);
      get_array(a, field.c_str());
      if (a.size() != n) fail(field + " has " + std::to_string(a.size()) + " entries, expected " + std::to_string(n));
    });
  }
  template <class E, class Each>
  void list(const char* name, std::vector<E>& entries, std::size_t min_bytes, Each each) {
    const auto n = get<uint64_t>((std::string(name) + " count").c_str());
    if (n > (b_.size() - pos_) / min_bytes) fail(std::string(name) + " count exceeds the file");
    entries.resize(n);
    for (E& e : entries) each(e);
  }
  bool done() const { return pos_ == b_.size(); }

 private:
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
  w.value<uint32_t>("version", kCheckpointFormatVersion);
  w.value<uint32_t>("reserved", 0);
  w.value<uint64_t>("payload size", 0);  // patched below
  walk_checkpoint(w, c);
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
           std::to_string(kCheckpointFormatVersion) + " only (written by " +
           (version < kCheckpointFormatVersion ? "an older" : "a newer") +
           " silodem): finish the run with the silodem that wrote it, or start it again without --resume");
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
  walk_checkpoint(r, c);
  if (!r.done()) r.fail("unread bytes after the last field");

  // Consistency: what the engine indexes with must be in range; what it divides by must be positive.
  if (fnv1a64(c.config_toml) != c.config_hash) r.fail("config hash does not match the stored config");
  const RunProgressState& g = c.progress;
  const ParticleArrays& p = c.particles;
  const std::size_t n = p.size();
  if (c.threads < 1) r.fail("threads < 1");
  if (c.step < 0 || g.phase_steps < 0 || g.fill_steps < 0 || c.open_step < 0 || c.open_step > c.step)
    r.fail("negative or inconsistent step counters");
  if (c.orifice_open != (g.phase != RunPhase::kFill)) r.fail("orifice state does not match the phase");
  if (g.phase == RunPhase::kFill && g.fill_steps > 0 && !settled_pile(g))
    r.fail("fill steps set inside an unfinished fill");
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
  for (int64_t s : g.resumes)
    if (s < 0 || s > c.step) r.fail("a resume step is out of range");
  if (const char* why = g.clog.inconsistency(c.step, c.exits.size())) r.fail(why);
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
