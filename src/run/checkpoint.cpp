// Owns: the checkpoint's walk, its header and checksum, decoding with consistency checks, the observers' states
// inside it, atomic file I/O, restore. Not here: the checkpoint schedule, signals and phases (run_driver.cpp),
// the byte format (core/state_io.hpp), each observer's own walk (snapshot.cpp, analysis/).
#include "run/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "sim/guards.hpp"
#include "core/io.hpp"

namespace dem {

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
constexpr std::size_t kExitBytes = sizeof(int64_t) + sizeof(int32_t) + sizeof(double);  // one ExitEvent saved

// The particle arrays (engine/particles.hpp lists them, for_each_array): count, array count, then each array.
template <class V>
void walk_particles(V& v, ParticleArrays& p) {
  uint32_t arrays = 0;
  p.for_each_array([&arrays](const auto&) { ++arrays; });
  uint64_t n = p.size();
  v.value("particle count", n);
  const uint32_t expected = arrays;
  v.value("array count", arrays);
  if constexpr (V::kLoading) {
    if (n == 0 || n > kMaxParticles) v.fail("particle count " + std::to_string(n) + " out of range");
    if (arrays != expected)
      v.fail("holds " + std::to_string(arrays) + " particle arrays, this silodem has " + std::to_string(expected) +
             " (another silodem version?)");
  }
  int k = 0;
  p.for_each_array([&](auto& a) {
    const std::string field = "particle array " + std::to_string(k++);
    v.array(field.c_str(), a);
    if constexpr (V::kLoading)
      if (a.size() != n) v.fail(field + " has " + std::to_string(a.size()) + " entries, expected " + std::to_string(n));
  });
}

}  // namespace

// The payload, in file order (core/state_io.hpp's walk convention).
template <class V>
void RunProgressState::walk(V& v) {
  v.choice("phase", phase, RunPhase::kRecorded);
  v.value("phase steps", phase_steps);
  v.value("fill steps", fill_steps);
  v.value("exits before recording", exits_before_recording);
  v.value("domain top", domain_top);
  v.value("wall seconds", wall_fill);
  v.value("wall seconds", wall_transient);
  v.value("wall seconds", wall_recorded);
  v.value("neighbour builds", neighbor_builds);
  v.list("resume", resumes, sizeof(int64_t), [&v](int64_t& s) { v.value("resume step", s); });
  v.text("fill source", fill_source);
  v.piece("clog detector", clog);
}

template <class V>
void CheckpointData::walk(V& v) {
  v.text("config", config_toml);
  v.value("config hash", config_hash);
  v.text("kernel", kernel);
  v.value("threads", threads);
  v.piece("progress", progress);
  v.value("step", step);
  v.flag("orifice state", orifice_open);
  v.value("open step", open_step);
  v.value("band", band_lo);
  v.value("rng state", rng);
  walk_particles(v, particles);
  v.list("exit", exits, kExitBytes, [&v](ExitEvent& e) {
    v.value("exit step", e.step);
    v.value("exit id", e.id);
    v.value("exit mass", e.mass);
  });
  v.piece("contact history", contact_history);
  v.list("observer", observer_states, sizeof(uint64_t), [&v](std::string& s) { v.text("observer state", s); });
}

std::string checkpoint_file_bytes(std::string_view payload) {
  CheckpointHeader h;
  std::copy(kCheckpointMagic.begin(), kCheckpointMagic.end(), h.magic.begin());
  h.payload_bytes = payload.size();
  StateWriter w;
  w.piece("header", h);
  std::string& out = w.bytes();
  out.append(payload);
  const uint64_t sum = fnv1a64(out);
  w.value("checksum", sum);
  return std::move(out);
}

std::string encode_checkpoint(const CheckpointData& c) { return checkpoint_file_bytes(state_bytes(c)); }

CheckpointData decode_checkpoint(std::string_view b, const std::string& source) {
  auto refuse = [&source](const std::string& why) { throw CheckpointError(source + ": " + why); };
  if (b.size() < kCheckpointMagic.size() || b.substr(0, kCheckpointMagic.size()) != kCheckpointMagic)
    refuse("not a silodem checkpoint (bad magic bytes)");
  if (b.size() < kCheckpointHeaderBytes) refuse("truncated checkpoint (" + std::to_string(b.size()) + " bytes)");
  CheckpointHeader h;
  load_state_bytes(h, b.substr(0, kCheckpointHeaderBytes), source, "checkpoint header");
  if (h.version != kCheckpointFormatVersion)
    refuse("checkpoint format version " + std::to_string(h.version) + ", this silodem reads version " +
           std::to_string(kCheckpointFormatVersion) + " only (written by " +
           (h.version < kCheckpointFormatVersion ? "an older" : "a newer") +
           " silodem): finish the run with the silodem that wrote it, or start it again without --resume");
  const uint64_t payload = h.payload_bytes;
  const uint64_t body = b.size() - kCheckpointHeaderBytes;
  if (body < kCheckpointTrailerBytes || payload != body - kCheckpointTrailerBytes) {
    if (body < kCheckpointTrailerBytes || payload > body - kCheckpointTrailerBytes)
      refuse("truncated checkpoint (" + std::to_string(b.size()) + " bytes, header says " +
             std::to_string(payload + kCheckpointHeaderBytes + kCheckpointTrailerBytes) + ")");
    refuse("checkpoint has trailing bytes after its checksum");
  }
  const std::size_t sum_at = b.size() - kCheckpointTrailerBytes;
  uint64_t sum = 0;
  std::memcpy(&sum, b.data() + sum_at, sizeof sum);
  if (fnv1a64(b.substr(0, sum_at)) != sum) refuse("checkpoint checksum mismatch (the file is corrupt)");

  StateReader r(b.substr(kCheckpointHeaderBytes, payload), source, "corrupt checkpoint");
  CheckpointData c;
  r.piece("payload", c);
  r.expect_end();
  c.source = source;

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

void save_observer_states(CheckpointData& c, const std::vector<std::unique_ptr<RunObserver>>& observers) {
  c.observer_states.clear();
  for (const auto& o : observers) {
    StateWriter w;
    o->save_state(w);
    c.observer_states.push_back(std::move(w.bytes()));
  }
}

void load_observer_states(const CheckpointData& c, const std::vector<std::unique_ptr<RunObserver>>& observers) {
  if (c.observer_states.size() != observers.size())
    throw CheckpointError((c.source.empty() ? "checkpoint" : c.source) + ": checkpoint holds " + std::to_string(c.observer_states.size()) +
                          " observer states, this run has " + std::to_string(observers.size()) +
                          " observers (another silodem version?)");
  const std::string source = c.source.empty() ? "checkpoint" : c.source;
  for (std::size_t k = 0; k < observers.size(); ++k) {
    StateReader r(c.observer_states[k], source, "corrupt checkpoint: " + observers[k]->state_name());
    observers[k]->load_state(r);
    r.expect_end();
  }
}

namespace {

// run.kernel as the checkpoint's config spells it (none when that config does not parse: nothing is adopted).
std::optional<std::string> checkpoint_kernel_spelling(const CheckpointData& c) {
  try {
    return parse_config(c.config_toml, "checkpoint").run_kernel;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The kernel `spelling` picks here for cfg's law, or "" when it names none that runs here.
std::string resolved_kernel(SimConfig cfg, const std::string& spelling) {
  cfg.run_kernel = spelling;
  try {
    return std::string(kernel_for(cfg).name);
  } catch (const std::invalid_argument&) {
    return "";
  }
}

}  // namespace

void check_checkpoint_config(const CheckpointData& c, SimConfig& cfg, const std::string& source) {
  const auto same = [&c](const SimConfig& now) {
    const std::string text = now.to_toml();
    return fnv1a64(text) == c.config_hash && text == c.config_toml;
  };
  if (same(cfg)) return;
  const std::optional<std::string> ck_spelling = checkpoint_kernel_spelling(c);
  const std::string now_kernel = resolved_kernel(cfg, cfg.run_kernel);
  // run.kernel names the kernel it resolves to: another spelling of the kernel the checkpoint ran (auto that
  // picks it here) is the same config, and the run goes on under the spelling it started with (config.toml, the
  // next checkpoints and fields.h5 then read as an uninterrupted run's) unless that spelling picks another here.
  if (ck_spelling && cfg.run_kernel != *ck_spelling && now_kernel == c.kernel &&
      resolved_kernel(cfg, *ck_spelling) == c.kernel) {
    cfg.run_kernel = *ck_spelling;
    if (same(cfg)) return;
  }
  std::string diff = config_differences(c.config_toml, cfg.to_toml(), "checkpoint");
  if (ck_spelling && cfg.run_kernel != *ck_spelling)
    diff += "; the checkpoint ran kernel " + c.kernel + ", run.kernel '" + cfg.run_kernel + "' resolves to " +
            (now_kernel.empty() ? std::string("no kernel that runs here") : now_kernel) + " here";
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
  c.contact_history = sim.contact_history();
  return c;
}

CheckpointData capture_checkpoint(const Simulation& sim, const RunProgressState& progress) {
  CheckpointData c = capture_checkpoint(sim);
  c.progress = progress;
  c.progress.neighbor_builds += sim.neighbor_list().builds;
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
  try {
    sim.restore_contact_history(c.contact_history);
  } catch (const std::invalid_argument& e) {
    refuse(std::string("contact history: ") + e.what());
  }
  // Positions and velocities the engine can step: finite, inside the silo, no blow-up (overlaps need the
  // neighbour list, which the first step builds; the guards check them from then on).
  if (auto v = check_physics(sim, c.progress.domain_top)) refuse("the saved state fails a physics guard: " + v->message());
  return sim;
}

}  // namespace dem
