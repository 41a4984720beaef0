// Owns: run_study: refusing case folders of another config, study.json, each case's shared piles and then its
// ensemble, the figures. Not here: the plan and which members share a pile (study.cpp), piles, ensembles.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "core/io.hpp"
#include "ensemble/ensemble_mpi.hpp"
#include "ensemble/piles.hpp"
#include "ensemble/python_tools.hpp"
#include "ensemble/study.hpp"
#include "ensemble/study_sweeps.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

nlohmann::json sweep_json(const SweepValue& v) {
  const toml::table t = toml::parse("v = " + v.toml);
  const toml::node& n = *t.get("v");
  if (auto d = n.value_exact<double>()) return *d;
  if (auto i = n.value_exact<int64_t>()) return *i;
  if (auto b = n.value_exact<bool>()) return *b;
  return v.label;
}

// study.json's "sweeps": for each sweep its key, the base case's value, and each value's case (name, D, H, N).
nlohmann::json sweeps_manifest(const StudyPlan& plan, const std::vector<StudyCase>& cases) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& sc : plan.sweep_cases()) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& pt : sc.points) {
      const auto c =
          std::find_if(cases.begin(), cases.end(), [&](const StudyCase& x) { return x.name() == pt.case_name; });
      if (c == cases.end()) throw ConfigError("study.sweeps: no case " + pt.case_name);  // lay_out lists every one
      const SweepValue typed = sweep_value_of(plan.case_config(*c), sc.key);  // 6 for a float key reads 6.0
      points.push_back({{"value", sweep_json(typed)}, {"label", pt.value.label}, {"case", pt.case_name},
                        {"D", c->orifice_width}, {"H", c->height}, {"N", c->particles}});
    }
    out.push_back({{"key", sc.key}, {"base", sweep_json(sc.base)}, {"base_case", sc.base_case}, {"points", points}});
  }
  return out;
}

// study.json as written before the cases run: the plan, its cases, its sweeps and how many fills are shared; with
// chains the protocol, the chains per case and the blocks per chain.
nlohmann::json study_manifest(const StudyPlan& plan, const std::vector<StudyCase>& cases, const StudyFills& fills,
                              int chains) {
  int shared = 0, sharing_members = 0;
  for (const auto& p : fills.piles) {
    if (!p.shared()) continue;
    ++shared;
    sharing_members += p.members;
  }
  nlohmann::json manifest = {{"runs", plan.runs},
                             {"steps", plan.steps},
                             {"orifice_sweep_height", plan.orifice_sweep_height},
                             {"height_sweep_orifice", plan.height_sweep_orifice},
                             {"cases", nlohmann::json::array()},
                             {"fills",
                              {{"distinct", fills.piles.size()},
                               {"shared", shared},
                               {"members_from_shared", sharing_members},
                               {"piles_dir", kPilesDirName}}}};
  for (const auto& c : cases)
    if (c.sweep_key.empty())
      manifest["cases"].push_back(
          {{"name", c.name()}, {"D", c.orifice_width}, {"H", c.height}, {"N", c.particles}});
  if (!plan.sweeps.empty()) manifest["sweeps"] = sweeps_manifest(plan, cases);
  if (chains > 0)
    manifest["chains"] = {{"protocol", protocol_name(plan.protocol)}, {"chains", chains},
                          {"blocks_per_chain", plan.case_members(chains) / chains},
                          {"blocks", plan.case_members(chains)}};
  return manifest;
}

// The shared piles case i's unfinished members start from, each once (most were filled by an earlier case).
std::vector<PileJob> piles_case_needs(const StudyFills& fills, std::size_t i, const fs::path& case_dir) {
  std::vector<PileJob> need;
  std::set<std::string> seen;
  for (int k = 0; k < static_cast<int>(fills.member_piles[i].size()); ++k) {
    const std::string& id = fills.member_piles[i][k];
    if (id.empty() || member_finished(case_dir, k) || !seen.insert(id).second) continue;
    const auto pile = std::find_if(fills.piles.begin(), fills.piles.end(), [&](const StudyPile& p) { return p.id == id; });
    if (pile == fills.piles.end()) throw std::logic_error("study: member pile " + id + " is not among the study's piles");
    need.push_back({id, pile->cfg});
  }
  return need;
}

// A chains case's line on the independence of its blocks (merged/summary.json's block_autocorrelation).
void print_block_autocorrelation(const std::string& name, const fs::path& merged_summary) {
  const nlohmann::json j = nlohmann::json::parse(read_file(merged_summary));
  if (!j.contains("block_autocorrelation")) return;
  const nlohmann::json& a = j["block_autocorrelation"];
  const auto r = [](const nlohmann::json& x) { return x.is_number() ? x.get<double>() : NAN; };
  std::fprintf(stderr,
               "study: %s: lag-1 autocorrelation r1 of %d block means (%d chains): discharge rate %.3f; v: median %.3f "
               "over %d bins, above 2/sqrt(n) = %.2f in %d; I: median %.3f over %d bins, above in %d\n",
               name.c_str(), a["blocks"].get<int>(), a["chains"].get<int>(), r(a["discharge_rate"]),
               r(a["v"]["median"]), a["v"]["bins"].get<int>(), r(a["threshold"]), a["v"]["beyond"].get<int>(),
               r(a["I"]["median"]), a["I"]["bins"].get<int>(), a["I"]["beyond"].get<int>());
}

// Case i: its piles, then its ensemble. Returns its entry of study.json's wall_seconds.cases.
nlohmann::json run_case(const StudyPlan& plan, const StudyCase& c, std::size_t i, const StudyFills& fills,
                        int chains, const fs::path& out, const StudyOptions& opts) {
  const std::vector<PileJob> need = piles_case_needs(fills, i, out / c.name());
  int filled = 0;
  const auto p0 = Clock::now();
  if (!need.empty()) {
    PileOptions po;
    po.jobs = opts.jobs;
    po.quiet = opts.quiet;
    po.label = c.name();
    po.world = opts.world;
    filled = make_piles(need, out / kPilesDirName, po);
  }
  const double piles_seconds = seconds_since(p0);
  EnsembleOptions eo;
  eo.piles_dir = out / kPilesDirName;
  eo.member_piles = fills.member_piles[i];
  eo.runs = plan.case_members(chains);
  eo.chains = chains;
  eo.jobs = opts.jobs;
  eo.quiet = opts.quiet;
  eo.label = c.name();
  eo.world = opts.world;
  eo.observers = opts.observers;
  const EnsembleResult r = run_ensemble(plan.case_config(c), out / c.name(), eo);
  if (chains > 0 && opts.world.rank == 0 && !opts.quiet)
    print_block_autocorrelation(c.name(), out / c.name() / "merged" / "summary.json");
  return {{"wall_seconds", r.wall_seconds}, {"computed", r.computed}, {"reused", r.reused},
          {"piles_filled", filled}, {"piles_wall_seconds", piles_seconds}};
}

}  // namespace

void run_study(const StudyPlan& plan, const fs::path& out, const StudyOptions& opts) {
  const auto t0 = Clock::now();
  const bool root_rank = opts.world.rank == 0;
  const auto cases = plan.cases();
  const int chains = plan.chain_count(opts.world.active ? opts.world.size : opts.jobs);
  // Before anything is filled: a case folder of another config is refused now, not after its piles.
  const auto check_case_folders = [&] {
    for (const auto& c : cases) check_ensemble_config(plan.case_config(c), out / c.name(), chains);
  };
  all_ranks_agree<ConfigError>(failure_of(root_rank, check_case_folders),
                               out.string() + ": refused by rank 0 (see its message)");
  const StudyFills fills = study_fills(plan, chains);
  nlohmann::json manifest = study_manifest(plan, cases, fills, chains);
  if (root_rank) {
    ensure_directory(out);
    write_file_atomic(out / "study.json", manifest.dump(2) + "\n");
  }
  nlohmann::json timing = nlohmann::json::object();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    if (root_rank && !opts.quiet)
      std::fprintf(stderr, "study: case %zu/%zu %s (D = %g, H = %g, N = %lld%s), %d %s of %lld steps%s\n", i + 1,
                   cases.size(), c.name().c_str(), c.orifice_width, c.height, static_cast<long long>(c.particles),
                   c.sweep_key.empty() ? "" : (", " + c.sweep_key + " = " + c.sweep_value.label).c_str(),
                   plan.case_members(chains), chains > 0 ? "blocks" : "members", static_cast<long long>(plan.steps),
                   chains > 0 ? (" in " + std::to_string(chains) + " chains").c_str() : "");
    timing[c.name()] = run_case(plan, c, i, fills, chains, out, opts);
  }
  if (!root_rank) return;
  const double member_seconds = seconds_since(t0);
  if (opts.figures) render_figures(out);
  manifest["wall_seconds"] = {{"ensembles", member_seconds}, {"total", seconds_since(t0)}, {"cases", timing}};
  write_file_atomic(out / "study.json", manifest.dump(2) + "\n");
}

}  // namespace dem
