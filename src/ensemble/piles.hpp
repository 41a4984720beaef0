// Owns: a study's shared fills: a pile's key (the member config table minus what the orifice-closed fill does not
// read) and id, filling the missing piles in DIR/piles/ (resumable, atomic), a member's start from one. Not here: which members share (study.cpp).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "run/checkpoint.hpp"

namespace dem {

// The config keys the orifice-closed fill does not read, left out of a pile's key. Only silo.orifice_width:
// while the orifice is closed the base is one plane (SiloGeometry::half_open() is 0, so the orifice edges sit at
// x = 0 and never touch a grain apart from the base itself), and no grain can exit (handle_exits returns at
// once). Every other key is in the key, so a key added to the config later is in it too. With
// silo.hopper_angle > 0 the hopper walls start at the orifice edges, so pile_key keeps silo.orifice_width.
const std::vector<std::string>& keys_not_read_by_the_fill();

// A pile's key: the member config's table (SimConfig::to_toml) without keys_not_read_by_the_fill(), plus the kernel
// the fill runs (run.kernel = "auto" resolves per CPU, and kernels may differ in the last bits). Two member
// configs with the same key fill bit-identical piles. pile_key_of resolves cfg.run_kernel (select_kernel).
std::string pile_key(const std::string& config_toml, std::string_view kernel);
std::string pile_key_of(const SimConfig& member_cfg);
// "pile-" and 16 hex digits (FNV-1a-64 of the key): the pile's folder name and the members' fill_source.
std::string pile_id(const std::string& key);

constexpr const char* kPilesDirName = "piles";     // DIR/piles/ of a study
constexpr const char* kPileFileName = "pile.bin";  // the settled pile (a checkpoint, checkpoint.hpp settled_pile)

// A pile is finished iff piles_dir/ID/pile.bin exists (its folder is renamed into place complete).
bool pile_finished(const std::filesystem::path& piles_dir, const std::string& id);

struct PileJob {
  std::string id;  // pile_id(pile_key_of(cfg))
  SimConfig cfg;   // a member config of that pile (any of its D)
};
struct PileOptions {
  int jobs = 0;       // piles at a time on this machine (0: one per core); one per rank under MPI
  bool quiet = false;
  std::string label;  // prefix of progress lines (the study's case name)
  MpiWorld world;
};

// Fills the piles of `jobs` not finished in piles_dir: each in piles_dir/ID.tmp/ (config.toml, pile.toml: the key,
// checkpoint.bin every run.checkpoint_every or 10 min, resumed by a rerun), then pile.bin, pile.json and the rename
// to piles_dir/ID. Local: `jobs` fills at a time in this process (one thread each, as members run single-
// threaded); under MPI pile j of the list goes to rank j % size. SIGINT/SIGTERM checkpoint the fills and throw
// RunError (rerun continues them); a failing fill throws RunError naming its pile. Returns the piles filled here.
int make_piles(const std::vector<PileJob>& jobs, const std::filesystem::path& piles_dir, const PileOptions& opts);

// The start of member_cfg from pile `id` (checked: the pile's key is the member's): the pile's settled state with
// the member's config, fill_source = id and no resumes. Resuming it opens the orifice at the member's D.
// Throws ConfigError (another config's pile) or CheckpointError (missing, corrupt, not a settled pile).
CheckpointData member_start_from_pile(const std::filesystem::path& piles_dir, const std::string& id,
                                      const SimConfig& member_cfg);

}  // namespace dem
