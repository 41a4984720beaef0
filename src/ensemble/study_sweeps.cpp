// Owns: reading and checking [study.sweeps] (keys, values, the keys the study sets), a value's label (its case
// folder's tail) and TOML text. Not here: the cases and their configs (study.cpp), the key table (config_table.cpp).
#include "ensemble/study_sweeps.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <set>

#include "kernels/contact_kernel.hpp"

namespace dem {
namespace {

// The shortest decimal text that reads back to exactly v (std::to_chars, fixed or exponent, whichever is shorter):
// 0.1, 2.5, 10, 0.0001, 1e-05, 1e+06.
std::string shortest_decimal(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool label_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '+' || c == '-';
}

// A TOML value as a sweep value: its label and a TOML text of the same type (a float keeps a '.' or an exponent, so
// 2.0 stays a float and an integer key refuses it). Throws ConfigError for arrays, tables, dates, unsafe strings.
SweepValue to_sweep_value(const toml::node& n, const std::string& where) {
  if (auto d = n.value_exact<double>()) {
    const std::string s = shortest_decimal(*d);
    return {s.find_first_of(".eEn") == std::string::npos ? s + ".0" : s, s};  // "n": inf, nan
  }
  if (auto i = n.value_exact<int64_t>()) return {std::to_string(*i), std::to_string(*i)};
  if (auto b = n.value_exact<bool>()) return {*b ? "true" : "false", *b ? "true" : "false"};
  if (auto s = n.value_exact<std::string>()) {
    if (s->empty() || !std::all_of(s->begin(), s->end(), label_char))
      throw ConfigError(where + ": the string \"" + *s +
                        "\" cannot name a case folder (only letters, digits and . _ + - are allowed)");
    return {"\"" + *s + "\"", *s};
  }
  throw ConfigError(where + ": every value must be a number, true/false or a string");
}

// Rewrites apply_override's "--set: ..." as "<where>: ...".
[[noreturn]] void rethrow_at(const ConfigError& e, const std::string& where) {
  std::string m = e.what();
  const std::string set = "--set: ";
  if (m.compare(0, set.size(), set) == 0) m = m.substr(set.size());
  throw ConfigError(where + ": " + m);
}

using Entries = std::vector<std::pair<std::string, const toml::node*>>;  // "section.key" -> its value

void flatten(const toml::table& t, const std::string& prefix, Entries& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix + std::string(k.str());
    if (const toml::table* sub = v.as_table())
      flatten(*sub, key + ".", out);
    else
      out.emplace_back(key, &v);
  }
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& keys_the_study_sets() {
  static const std::vector<std::pair<std::string, std::string>> keys = {
      {"particles.count", "the study sets N per fill height (study.heights and study.particle_counts): sweep H there"},
      {"run.steps", "the study sets it (study.steps, or --steps)"},
      {"run.seed", "each member's seed is derived from it: the members already vary the seed"},
      {"run.threads", "the study runs every member on one thread"},
  };
  return keys;
}

void apply_sweep_value(SimConfig& cfg, const std::string& key, const SweepValue& v, const std::string& where) {
  try {
    apply_override(cfg, key + "=" + v.toml);
  } catch (const ConfigError& e) {
    rethrow_at(e, where);
  }
}

SweepValue sweep_value_of(const SimConfig& cfg, const std::string& key) {
  const toml::table t = toml::parse(cfg.to_toml());
  const toml::node* n = t.at_path(key).node();
  if (!n) throw ConfigError("study.sweeps: no key '" + key + "' in the resolved config");
  return to_sweep_value(*n, "study.sweeps: '" + key + "'");
}

std::vector<StudySweep> read_sweeps(const toml::table& sweeps, const SimConfig& base, const std::string& where) {
  Entries entries;
  flatten(sweeps, "", entries);
  const std::vector<std::string> known = config_keys();
  std::vector<StudySweep> out;
  for (const auto& [key, node] : entries) {
    const std::string at = where + ": [study.sweeps] '" + key + "'";
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      SimConfig probe = base;  // apply_override's message names the key and suggests a near one
      try {
        apply_override(probe, key + "=0");
      } catch (const ConfigError& e) {
        rethrow_at(e, where + ": [study.sweeps]");
      }
    }
    for (const auto& [set, why] : keys_the_study_sets())
      if (key == set) throw ConfigError(at + ": cannot be swept: " + why);
    const toml::array* values = node->as_array();
    if (!values) throw ConfigError(at + " must be an array of values, e.g. [0.1, 0.2]");
    if (values->empty()) throw ConfigError(at + " has no values");
    StudySweep sw{key, {}};
    std::set<std::string> seen;
    for (const toml::node& v : *values) {
      SweepValue sv = to_sweep_value(v, at);
      SimConfig probe = base;
      apply_sweep_value(probe, key, sv, where + ": [study.sweeps]");
      if (key == "run.kernel") {  // the one key whose values are checked where a run starts, not by validate()
        try {
          select_kernel(sv.label);
        } catch (const std::invalid_argument& e) {
          throw ConfigError(at + ": " + e.what());
        }
      }
      if (!seen.insert(sv.label).second) throw ConfigError(at + " lists the value " + sv.label + " twice");
      sw.values.push_back(std::move(sv));
    }
    out.push_back(std::move(sw));
  }
  return out;
}

}  // namespace dem
