// Owns: the checkpoint of one member (versioned binary format with a checksum), its atomic writing,
// its strict reading, and putting a Simulation back from it. Not here: when to write one (run_driver.cpp).
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "core/config.hpp"
#include "core/fnv1a.hpp"
#include "core/state_io.hpp"
#include "engine/particles.hpp"
#include "run/run_observer.hpp"
#include "run/clog_state.hpp"
#include "sim/simulation.hpp"

namespace dem {

// A checkpoint that cannot be used (missing, truncated, corrupt, other version, other config) is a
// CheckpointError (exit status 2); the message names the file and the reason.

// Layout (little-endian): CheckpointHeader | payload | u64 FNV-1a-64 of everything before it. The payload is
// CheckpointData's walk (core/state_io.hpp). Bump the version whenever the payload changes; other versions are
// refused (a run is finished by the silodem that started it, or started again).
// 2: the list of steps resumed from (RunProgressState::resumes); the snapshot observer's state (frames on disk).
// 3: where the member's pile came from (RunProgressState::fill_source); a settled pile (a study's shared fill).
// 4: one serialization: every piece, the observers' states included, walks over StateWriter/StateReader (the
//    observers' own magic bytes and layouts are gone; the accumulators are saved block by block).
// 5: each contact's rolling displacement beside its shear displacement (contact.rolling = "sds").
constexpr uint32_t kCheckpointFormatVersion = 5;
constexpr std::string_view kCheckpointMagic = "SDEMCKPT";
constexpr const char* kCheckpointFileName = "checkpoint.bin";

// The fixed-size head of a checkpoint file, read and written by its walk (the one place its offsets live).
struct CheckpointHeader {
  std::array<char, 8> magic{};
  uint32_t version = kCheckpointFormatVersion;
  uint32_t reserved = 0;
  uint64_t payload_bytes = 0;
  static constexpr std::size_t kBytes = sizeof(magic) + sizeof(version) + sizeof(reserved) + sizeof(payload_bytes);
  template <class V>
  void walk(V& v) {
    v.value("magic", magic);
    v.value("format version", version);
    v.value("reserved", reserved);
    v.value("payload size", payload_bytes);
  }
};
static_assert(kCheckpointMagic.size() == sizeof(CheckpointHeader::magic));
constexpr std::size_t kCheckpointHeaderBytes = CheckpointHeader::kBytes;  // magic + version + reserved + payload size
constexpr std::size_t kCheckpointTrailerBytes = 8;                       // checksum

// A whole checkpoint file around `payload`: the header (this version) before it, the checksum after.
std::string checkpoint_file_bytes(std::string_view payload);

enum class RunPhase : uint8_t { kFill = 0, kTransient = 1, kRecorded = 2 };
const char* phase_name(RunPhase p);

// Where the member's phase sequence stands (run_driver.cpp's bookkeeping, saved with the state).
struct RunProgressState {
  RunPhase phase = RunPhase::kFill;
  int64_t phase_steps = 0;        // steps done in the current phase
  int64_t fill_steps = 0;         // steps the fill took (final once phase > fill)
  uint64_t exits_before_recording = 0;
  double domain_top = 0.0;        // [d] highest a grain can legitimately be (guards)
  double wall_fill = 0.0, wall_transient = 0.0, wall_recorded = 0.0;  // [s] summed over sessions
  int64_t neighbor_builds = 0;    // builds in earlier sessions (the resumed Simulation counts from 0)
  std::vector<int64_t> resumes;   // the step each earlier session resumed from (summary.json "resumes")
  std::string fill_source;        // "": the member filled its own pile; else the shared pile's id (summary.json)
  ClogState clog;                 // the clog detector's (run/clog_detector.hpp); empty with clogging off
  template <class V>
  void walk(V& v);
};

// A settled pile: the fill is done and the orifice not yet opened (phase fill, fill_steps = phase_steps > 0). A
// member's own checkpoints are never in this state (they hold fill_steps = 0 until the opening, which is in the
// same step); a study's shared pile (ensemble/piles.hpp) and a member's start from it are. Resuming from one
// opens the orifice with the resuming config's D: the orifice-closed fill does not read D.
inline bool settled_pile(const RunProgressState& g) {
  return g.phase == RunPhase::kFill && g.fill_steps > 0 && g.phase_steps == g.fill_steps;
}

// A chain block's start (ensemble/chain_blocks.hpp): the end state of the chain's previous block, its transient
// done and nothing recorded yet (phase transient, phase_steps = run.transient_steps), fill_source naming that block
// after kBlockSourcePrefix. Like a start from a pile it is not a resume; resuming it starts recording at once.
inline constexpr std::string_view kBlockSourcePrefix = "chain:";
inline bool block_start(const RunProgressState& g) {
  return g.phase == RunPhase::kTransient && g.fill_source.starts_with(kBlockSourcePrefix);
}

struct CheckpointData {
  std::string config_toml;        // the resolved config (SimConfig::to_toml)
  uint64_t config_hash = 0;       // config_hash() of it
  std::string kernel;             // resolved kernel name
  int64_t threads = 1;
  RunProgressState progress;
  int64_t step = 0;
  bool orifice_open = false;
  int64_t open_step = 0;
  double band_lo = 0.0;
  std::array<uint64_t, 4> rng{};
  ParticleArrays particles;       // every array, in memory order
  std::vector<ExitEvent> exits;
  ContactHistoryState contact_history;  // the tangential springs (empty lists when contact.k_t = 0)
  std::vector<std::string> observer_states;  // one per observer, recorded phase only: its walk's bytes
  std::string source;             // not saved: the file it was read from (names it in later refusals)
  template <class V>
  void walk(V& v);
};

uint64_t config_hash(const SimConfig& cfg);  // FNV-1a-64 of cfg.to_toml() (every key, round-trip exact)

std::string encode_checkpoint(const CheckpointData& c);
// Checks magic, version, size, checksum, then every field (sizes, ids a permutation, indices in range).
// Throws CheckpointError naming `source` and the reason. Never reads out of bounds (fuzzed).
CheckpointData decode_checkpoint(std::string_view bytes, const std::string& source);

// The checkpoint file of a run dir, or `path` itself when it is a file.
std::filesystem::path checkpoint_path(const std::filesystem::path& dir_or_file);
// Atomic (tmp, fsync, rename): the previous checkpoint stays whole if this one fails (OutputError).
void write_checkpoint(const std::filesystem::path& file, const CheckpointData& c);
CheckpointData read_checkpoint(const std::filesystem::path& file);  // CheckpointError

// The observers' states into c (save_state, in the recorded phase), and back (load_state): CheckpointError
// naming c.source when the count differs or a state is malformed.
void save_observer_states(CheckpointData& c, const std::vector<std::unique_ptr<RunObserver>>& observers);
void load_observer_states(const CheckpointData& c, const std::vector<std::unique_ptr<RunObserver>>& observers);

// Refuses a checkpoint written for another config, naming the keys that differ. run.kernel is compared by the
// kernel it resolves to (kernel_for): a spelling that picks the kernel the checkpoint ran (auto, or its name) is
// accepted, and cfg takes the checkpoint's spelling; a refusal over run.kernel names both kernels.
void check_checkpoint_config(const CheckpointData& c, SimConfig& cfg, const std::string& source);

// Captures the simulation's state (everything but progress and observers, which the caller fills).
CheckpointData capture_checkpoint(const Simulation& sim);
// The same with the run's progress (its neighbour builds counting this session's): a checkpoint, a pile, an end state.
CheckpointData capture_checkpoint(const Simulation& sim, const RunProgressState& progress);
// A Simulation in exactly the saved state. Its neighbour list is rebuilt on the first step; the run driver
// forces the same rebuild at every checkpoint-grid step of an uninterrupted run, so both stay bitwise equal.
// Refuses (CheckpointError naming `source`) a state cfg cannot step: wrong N, diameters outside the config's
// range, a domain top out of range, or a state that fails the physics guards.
Simulation restore_simulation(const SimConfig& cfg, const CheckpointData& c, const std::string& source);

}  // namespace dem
