// Owns: pile keys and ids, the piles folder's life cycle (tmp folder, resume, publish), the pile workers, a member's
// start checkpoint from a pile. Not here: the fill loop (run_driver.cpp fill_pile), which members share (study.cpp).
#include "ensemble/piles.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "core/fnv1a.hpp"
#include "core/folder_lock.hpp"
#include "core/io.hpp"
#include "kernels/contact_kernel.hpp"
#include "run/run_driver.hpp"
#include "run/signals.hpp"
#include "sim/state_hash.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

constexpr const char* kKeyFileName = "pile.toml";      // the pile's key, as text
constexpr const char* kConfigFileName = "config.toml";  // the member config it was filled with (its D is one of many)

fs::path pile_tmp(const fs::path& piles_dir, const std::string& id) { return piles_dir / (id + ".tmp"); }

// Fills one pile to the end (resuming its tmp folder's checkpoint when it is this pile's) and publishes it.
void fill_one(const PileJob& job, const fs::path& piles_dir) {
  const fs::path tmp = pile_tmp(piles_dir, job.id), final_dir = piles_dir / job.id;
  const std::string key = pile_key_of(job.cfg);
  SimConfig cfg = job.cfg;
  std::optional<CheckpointData> ck;
  std::error_code ec;
  if (fs::exists(tmp / kCheckpointFileName, ec)) {
    try {  // the config it was started with (another D of the same pile is as good)
      if (read_file(tmp / kKeyFileName) != key) throw CheckpointError("its pile.toml is another pile's");
      cfg = parse_config(read_file(tmp / kConfigFileName), (tmp / kConfigFileName).string());
      if (pile_key_of(cfg) != key) throw CheckpointError("its config.toml is another pile's");
      ck = read_checkpoint(tmp / kCheckpointFileName);
      check_checkpoint_config(*ck, cfg, (tmp / kCheckpointFileName).string());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "piles: %s: cannot resume its fill (%s); filling it again\n", job.id.c_str(), e.what());
      ck.reset();
      cfg = job.cfg;
    }
  }
  if (!ck) {
    fs::remove_all(tmp);  // a crashed attempt's leftovers
    ensure_directory(tmp);
    write_file_atomic(tmp / kKeyFileName, key);
    write_file_atomic(tmp / kConfigFileName, cfg.to_toml());
  } else {
    remove_stale_temporaries(tmp);
  }
  RunOptions ro;
  ro.quiet = true;
  ro.resume = ck ? &*ck : nullptr;
  const RunProgressState st = fill_pile(cfg, tmp, tmp / kPileFileName, ro);
  const CheckpointData pile = read_checkpoint(tmp / kPileFileName);  // as every member will read it
  const nlohmann::json info = {
      {"id", job.id},
      {"particles", pile.particles.size()},
      {"seed", cfg.run_seed},
      {"kernel", pile.kernel},
      {"threads", pile.threads},
      {"fill_steps", st.fill_steps},
      {"wall_seconds", {{"fill", st.wall_fill}}},
      {"neighbor_builds", st.neighbor_builds},
      {"resumes", st.resumes},
      {"state_hash", hash_hex(state_hash(pile.particles))},
  };
  write_file_atomic(tmp / "pile.json", info.dump(2) + "\n");
  remove_stale_temporaries(tmp);
  publish_folder(tmp, final_dir, "the pile");  // only an unfinished folder can be there: finished piles are kept
}

}  // namespace

const std::vector<std::string>& keys_not_read_by_the_fill() {
  static const std::vector<std::string> keys = {"silo.orifice_width"};
  return keys;
}

std::string pile_key(const std::string& config_toml, std::string_view kernel) {
  toml::table t;
  try {
    t = toml::parse(std::string_view(config_toml), std::string_view("pile key"));
  } catch (const toml::parse_error& e) {
    throw ConfigError(std::string("pile key: not a resolved config: ") + std::string(e.description()));
  }
  // A hopper's walls rise from the orifice edges: its fill reads silo.orifice_width.
  const auto* silo = t["silo"].as_table();
  const bool hopper = silo && silo->contains("hopper_angle") && (*silo)["hopper_angle"].value_or(0.0) != 0.0;
  for (const std::string& k : keys_not_read_by_the_fill()) {
    if (hopper && k == "silo.orifice_width") continue;
    const auto dot = k.find('.');
    if (auto* section = t[k.substr(0, dot)].as_table()) section->erase(k.substr(dot + 1));
  }
  t.insert_or_assign("pile", toml::table{{"kernel", std::string(kernel)}});
  std::ostringstream s;
  s << t << "\n";
  return s.str();
}

std::string pile_key_of(const SimConfig& member_cfg) {
  return pile_key(member_cfg.to_toml(), kernel_for(member_cfg).name);
}

std::string pile_id(const std::string& key) { return "pile-" + hash_hex(fnv1a64(key)); }

bool pile_finished(const fs::path& piles_dir, const std::string& id) {
  std::error_code ec;
  return fs::exists(piles_dir / id / kPileFileName, ec);
}

int make_piles(const std::vector<PileJob>& jobs, const fs::path& piles_dir, const PileOptions& opts) {
  const MpiWorld& world = opts.world;
  all_ranks_agree<OutputError>(failure_of(world.rank == 0, [&] { ensure_directory(piles_dir); }),
                               piles_dir.string() + ": refused by rank 0");
  if (!world.active) lock_folder(piles_dir / kLockFileName, "study is filling piles");  // ConfigError: another does
  std::vector<const PileJob*> todo;
  std::string failure = failure_of(true, [&] {
    for (std::size_t j = world.rank; j < jobs.size(); j += world.size)
      if (!pile_finished(piles_dir, jobs[j].id)) todo.push_back(&jobs[j]);
  });
  int workers = opts.jobs > 0 ? opts.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (world.active) workers = 1;
  workers = std::max(1, std::min<int>(workers, static_cast<int>(todo.size())));
  const std::string label = opts.label.empty() ? "piles" : "piles " + opts.label;
  if (!opts.quiet && !todo.empty())
    std::fprintf(stderr, "%s: filling %zu shared piles, %d at a time\n", label.c_str(), todo.size(), workers);

  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex m;
  bool stopped = false;
  const StopSignalScope signals;
  auto worker = [&] {
    for (;;) {
      {
        const std::lock_guard<std::mutex> g(m);
        if (!failure.empty() || stopped || pending_stop_signal()) return;
      }
      const std::size_t j = next++;
      if (j >= todo.size()) return;
      try {
        fill_one(*todo[j], piles_dir);
        const int n = ++done;
        if (!opts.quiet) std::fprintf(stderr, "%s: %d/%zu piles filled\n", label.c_str(), n, todo.size());
      } catch (const Interrupted&) {
        const std::lock_guard<std::mutex> g(m);
        stopped = true;
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> g(m);
        if (failure.empty()) failure = todo[j]->id + " (" + (piles_dir / (todo[j]->id + ".tmp")).string() + "): " + e.what();
      }
    }
  };
  if (failure.empty()) {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }
  if ((stopped || pending_stop_signal()) && failure.empty()) {
    const int sig = pending_stop_signal();
    failure = std::string("stopped by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a stop request") +
              "; filled piles are kept and interrupted fills resume from their checkpoints: rerun the same command";
  }
  all_ranks_agree<RunError>(failure.empty() ? failure : "piles: " + failure,
                            "piles: a fill failed on another rank (see its message); rerun to resume");
  return done.load();
}

CheckpointData member_start_from_pile(const fs::path& piles_dir, const std::string& id, const SimConfig& member_cfg) {
  const fs::path dir = piles_dir / id;
  const std::string key = pile_key_of(member_cfg);
  const std::string stored = read_file<ConfigError>(dir / kKeyFileName, "pile key");
  if (stored != key)
    throw ConfigError(dir.string() + " holds the pile of another config (" +
                      config_differences(stored, key, "pile.toml") + "): delete the folder and rerun");
  CheckpointData c;
  try {
    c = read_checkpoint(dir / kPileFileName);
  } catch (const CheckpointError& e) {
    throw CheckpointError(std::string(e.what()) + "; delete " + dir.string() + " and rerun to fill it again");
  }
  if (!settled_pile(c.progress))
    throw CheckpointError((dir / kPileFileName).string() + ": not a settled pile (phase " +
                          phase_name(c.progress.phase) + ")");
  c.config_toml = member_cfg.to_toml();
  c.config_hash = fnv1a64(c.config_toml);
  c.threads = member_cfg.run_threads;
  c.progress.fill_source = id;
  c.progress.resumes.clear();  // the pile's interruptions are not the member's
  return c;
}

}  // namespace dem
