// Owns: parsing a study config's [study] table, the case list (the paper's, then the sweeps'), which members share a
// pile. Not here: running the study (study_run.cpp), [study.sweeps] (study_sweeps.cpp), members, piles.
#include "ensemble/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <toml++/toml.h>

#include "ensemble/piles.hpp"
#include "ensemble/study_sweeps.hpp"
#include "core/io.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

std::string format_length(double v) {
  std::ostringstream s;
  s << v;  // 14 -> "14", 12.5 -> "12.5"
  return s.str();
}

constexpr int64_t kMaxChains = 100000;  // study.chains: far beyond any machine's cores, below int's range

template <class T>
std::vector<T> read_array(const toml::table& t, const char* key, const std::string& where) {
  std::vector<T> out;
  const toml::array* a = t[key].as_array();
  if (!a) throw ConfigError(where + ": [study] " + key + " must be an array");
  for (const auto& e : *a) {
    if (auto v = e.value<T>())
      out.push_back(*v);
    else
      throw ConfigError(where + ": [study] " + key + ": every element must be a number");
  }
  return out;
}

template <class T>
T read_number(const toml::table& t, const char* key, T fallback, const std::string& where) {
  if (!t.contains(key)) return fallback;
  if (auto v = t[key].value<T>()) return *v;
  throw ConfigError(where + ": [study] " + key + " must be a number");
}

StudyProtocol protocol_named(const std::string& name, const std::string& where) {
  if (name == "members") return StudyProtocol::kMembers;
  if (name == "chains") return StudyProtocol::kChains;
  std::string why = where;
  why.append(" must be \"members\" or \"chains\", not '").append(name).append("'");
  throw ConfigError(why);
}

// study.protocol and study.chains (chains only: members have no chains to count).
void read_protocol(const toml::table& t, StudyPlan& p, const std::string& where) {
  if (t.contains("protocol")) {
    const auto name = t["protocol"].value_exact<std::string>();
    if (!name) throw ConfigError(where + ": study.protocol must be a string, \"members\" or \"chains\"");
    p.protocol = protocol_named(*name, where + ": study.protocol");
  }
  if (!t.contains("chains")) return;
  const auto c = t["chains"].value_exact<int64_t>();
  if (!c || *c < 1 || *c > kMaxChains)
    throw ConfigError(where + ": study.chains must be an integer from 1 to " + std::to_string(kMaxChains));
  if (p.protocol != StudyProtocol::kChains)
    throw ConfigError(where + ": study.chains is read only with study.protocol = \"chains\"");
  p.chains = static_cast<int>(*c);
}

void check_plan(const StudyPlan& p, const std::string& where) {
  if (p.runs < 1) throw ConfigError(where + ": study.runs must be at least 1");
  if (p.steps < 1) throw ConfigError(where + ": study.steps must be at least 1");
  if (p.heights.size() != p.particle_counts.size())
    throw ConfigError(where + ": study.heights and study.particle_counts must have the same length");
  bool found = false;
  for (double h : p.heights) found = found || h == p.orifice_sweep_height;
  if (!found)
    throw ConfigError(where + ": study.orifice_sweep_height = " + format_length(p.orifice_sweep_height) +
                      " is not one of study.heights (its N comes from there)");
  if (p.orifice_widths.empty() && p.heights.empty()) throw ConfigError(where + ": the study has no cases");
}

}  // namespace

std::string StudyCase::name() const {
  if (!sweep_key.empty()) return "sweep-" + sweep_key + "-" + sweep_value.label;
  return "D" + format_length(orifice_width) + "-H" + format_length(height);
}

namespace {

int64_t count_for(const StudyPlan& p, double h) {
  for (std::size_t i = 0; i < p.heights.size(); ++i)
    if (p.heights[i] == h) return p.particle_counts[i];
  throw ConfigError("study: no particle count for H = " + format_length(h));
}

// The D and H sweeps' cases; then each sweep's values at the base case, a value whose case config is already a case's
// (the base's own value: the base case) being that case, not a new one. sweeps: where each value is (may be null).
std::vector<StudyCase> lay_out(const StudyPlan& p, std::vector<SweepCases>* sweeps) {
  std::vector<StudyCase> out;
  for (double d : p.orifice_widths)
    out.push_back({d, p.orifice_sweep_height, count_for(p, p.orifice_sweep_height), "", {}});
  for (std::size_t i = 0; i < p.heights.size(); ++i) {
    const StudyCase c{p.height_sweep_orifice, p.heights[i], p.particle_counts[i], "", {}};
    bool dup = false;
    for (const auto& o : out) dup = dup || o.name() == c.name();
    if (!dup) out.push_back(c);
  }
  if (p.sweeps.empty()) return out;
  std::vector<std::string> configs;  // out[i]'s config
  for (const auto& c : out) configs.push_back(p.case_config(c).to_toml());
  const StudyCase base{p.height_sweep_orifice, p.orifice_sweep_height, count_for(p, p.orifice_sweep_height), "", {}};
  const SimConfig base_cfg = p.case_config(base);
  for (const auto& sw : p.sweeps) {
    SweepCases sc{sw.key, sweep_value_of(base_cfg, sw.key), base.name(), {}};
    for (const auto& v : sw.values) {
      StudyCase c = base;
      c.sweep_key = sw.key;
      c.sweep_value = v;
      const SimConfig cfg = p.case_config(c);
      c.orifice_width = cfg.silo_orifice_width;  // a sweep of silo.orifice_width moves D
      const std::string text = cfg.to_toml();
      const auto same = std::find(configs.begin(), configs.end(), text);
      if (same != configs.end()) {
        sc.points.push_back({v, out[same - configs.begin()].name()});
        continue;
      }
      configs.push_back(text);
      out.push_back(c);
      sc.points.push_back({v, c.name()});
    }
    if (sweeps) sweeps->push_back(std::move(sc));
  }
  return out;
}

}  // namespace

std::vector<StudyCase> StudyPlan::cases() const { return lay_out(*this, nullptr); }

const char* protocol_name(StudyProtocol p) { return p == StudyProtocol::kChains ? "chains" : "members"; }

int StudyPlan::chain_count(int jobs) const {
  if (protocol != StudyProtocol::kChains) return 0;
  if (chains > 0) return chains;
  return jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

int StudyPlan::case_members(int c) const { return c > 0 ? c * ((runs + c - 1) / c) : runs; }

std::vector<SweepCases> StudyPlan::sweep_cases() const {
  std::vector<SweepCases> out;
  lay_out(*this, &out);
  return out;
}

SimConfig StudyPlan::case_config(const StudyCase& c) const {
  SimConfig cfg = base;
  cfg.silo_orifice_width = c.orifice_width;
  cfg.particles_count = c.particles;
  cfg.run_steps = steps;
  if (!c.sweep_key.empty()) apply_sweep_value(cfg, c.sweep_key, c.sweep_value, "study case " + c.name());
  if (cfg.output_snapshot_every == 0 && snapshots_per_member > 0)
    cfg.output_snapshot_every = std::max<int64_t>(1, steps / snapshots_per_member);
  if (c.sweep_key.empty()) {
    cfg.validate();
    return cfg;
  }
  try {
    cfg.validate();
  } catch (const ConfigError& e) {
    throw ConfigError("study case " + c.name() + " ([study.sweeps] '" + c.sweep_key + "' = " + c.sweep_value.label +
                      "): " + e.what());
  }
  return cfg;
}

StudyPlan load_study(const std::string& path) {
  const std::string text = read_file<ConfigError>(path, "study config");
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(path + ": not valid TOML: " + std::string(e.description()));
  }
  const toml::table* st = root["study"].as_table();
  if (!st) throw ConfigError(path + ": no [study] table (is this a study config? see configs/paper.toml)");
  StudyPlan p;
  for (const auto& [k, v] : *st) {
    static const char* known[] = {"runs", "steps", "orifice_widths", "orifice_sweep_height", "heights",
                                  "particle_counts", "height_sweep_orifice", "snapshots_per_member", "sweeps",
                                  "protocol", "chains"};
    bool ok = false;
    for (const char* n : known) ok = ok || k.str() == n;
    if (!ok) throw ConfigError(path + ": unknown key 'study." + std::string(k.str()) + "'");
  }
  p.runs = static_cast<int>(read_number<int64_t>(*st, "runs", p.runs, path));
  p.steps = read_number<int64_t>(*st, "steps", p.steps, path);
  p.orifice_widths = read_array<double>(*st, "orifice_widths", path);
  p.orifice_sweep_height = read_number<double>(*st, "orifice_sweep_height", p.orifice_sweep_height, path);
  p.heights = read_array<double>(*st, "heights", path);
  p.particle_counts = read_array<int64_t>(*st, "particle_counts", path);
  p.height_sweep_orifice = read_number<double>(*st, "height_sweep_orifice", p.height_sweep_orifice, path);
  p.snapshots_per_member = static_cast<int>(read_number<int64_t>(*st, "snapshots_per_member", 1, path));
  read_protocol(*st, p, path);
  toml::table sweeps;
  if (st->contains("sweeps")) {
    const toml::table* t = (*st)["sweeps"].as_table();
    if (!t) throw ConfigError(path + ": study.sweeps must be a table ([study.sweeps], one key = [values] a line)");
    sweeps = *t;
  }
  root.erase("study");
  std::ostringstream rest;
  rest << root << "\n";
  p.base = parse_config(rest.str(), path);
  p.sweeps = read_sweeps(sweeps, p.base, path);
  check_plan(p, path);
  return p;
}

void apply_study_overrides(StudyPlan& plan, const std::vector<std::string>& sets, int runs, int64_t steps) {
  for (const auto& s : sets) apply_override(plan.base, s);
  if (runs > 0) plan.runs = runs;
  if (steps > 0) plan.steps = steps;
  plan.base.validate();
  for (const auto& c : plan.cases()) plan.case_config(c);  // every case validates before anything runs
}

void apply_protocol_overrides(StudyPlan& plan, const std::string& protocol, int chains) {
  if (!protocol.empty()) plan.protocol = protocol_named(protocol, "--protocol");
  if (chains < 0 || chains > kMaxChains)
    throw ConfigError("--chains must be from 1 to " + std::to_string(kMaxChains));
  if (chains > 0 && plan.protocol != StudyProtocol::kChains)
    throw ConfigError("--chains: only with the chains protocol (study.protocol = \"chains\" or --protocol chains)");
  if (chains > 0) plan.chains = chains;
  if (plan.protocol != StudyProtocol::kChains) plan.chains = 0;  // --protocol members over a chains config
}

StudyFills study_fills(const StudyPlan& plan, int chains) {
  StudyFills f;
  const auto cases = plan.cases();
  std::map<std::string, std::size_t> index;  // id -> f.piles
  std::vector<std::vector<std::size_t>> of(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const SimConfig base = plan.case_config(cases[i]);
    for (int k = 0; k < plan.case_fillers(chains); ++k) {  // a chain's first block is member k = its chain
      const SimConfig m = member_config(base, k);
      const std::string id = pile_id(pile_key_of(m));
      auto [it, fresh] = index.try_emplace(id, f.piles.size());
      if (fresh) f.piles.push_back({id, m, i, 0});
      ++f.piles[it->second].members;
      of[i].push_back(it->second);
    }
  }
  for (const auto& members : of) {
    f.member_piles.emplace_back();
    for (std::size_t p : members) f.member_piles.back().push_back(f.piles[p].shared() ? f.piles[p].id : "");
  }
  return f;
}

}  // namespace dem
