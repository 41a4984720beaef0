// Owns: parsing and validation of SimConfig, driven by the key table (config_table.cpp).
// Not here: the table's rows (config_table.cpp), its listing (config_keys.cpp), what the keys do (docs/MODEL.md).
#include "core/config.hpp"
#include "core/config_table.hpp"

#include "core/damping.hpp"
#include "core/particle_sizes.hpp"

#include "core/io.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <type_traits>
#include <map>
#include <numbers>
#include <sstream>
#include <variant>

#include <toml++/toml.h>

namespace dem {
using config_detail::key_table;
using config_detail::KeySpec;
namespace {

constexpr double kMaxDomainHeight = 5000.0;  // [d] the tallest pile (or hopper) validate() accepts

}  // namespace

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1] ? 1 : 0)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& key) {
  std::string best;
  std::size_t best_d = 4;  // suggest only close names
  for (const auto& k : key_table()) {
    const std::size_t d = edit_distance(key, k.name);
    if (d < best_d) { best_d = d; best = k.name; }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

const KeySpec* find_key(const std::string& name) {
  for (const auto& k : key_table())
    if (name == k.name) return &k;
  return nullptr;
}

std::string fmt_range(const KeySpec& k) { return range_text(k.lo, k.hi, k.ends); }

bool in_range(const KeySpec& k, double v) {
  return (k.ends.lo_open ? v > k.lo : v >= k.lo) && (k.ends.hi_open ? v < k.hi : v <= k.hi);
}

// "... is out of range [0, 90)", saying so when v is the excluded bound itself.
std::string out_of_range(const KeySpec& k, const std::string& where, const std::string& value, double v) {
  std::string m = where + ": key '" + k.name + "' = " + value + " is out of range " + fmt_range(k);
  char bound[48];
  if (k.ends.hi_open && v == k.hi) std::snprintf(bound, sizeof bound, " (below %g, not %g itself)", k.hi, k.hi);
  else if (k.ends.lo_open && v == k.lo) std::snprintf(bound, sizeof bound, " (above %g, not %g itself)", k.lo, k.lo);
  else bound[0] = '\0';
  return m + bound;
}

// Stores one TOML value into the member named by `spec`, checking type and range.
void assign(SimConfig& cfg, const KeySpec& spec, const toml::node& node, const std::string& where) {
  const std::string key = spec.name;
  std::visit(
      [&](auto member) {
        using T = std::remove_reference_t<decltype(cfg.*member)>;
        if constexpr (std::is_same_v<T, double>) {
          std::optional<double> v = node.value_exact<double>();
          if (!v) {
            if (auto iv = node.value_exact<int64_t>()) v = static_cast<double>(*iv);
          }
          if (!v) throw ConfigError(where + ": key '" + key + "' must be a number");
          if (!std::isfinite(*v) || !in_range(spec, *v))
            throw ConfigError(out_of_range(spec, where, std::to_string(*v), *v));
          cfg.*member = *v;
        } else if constexpr (std::is_same_v<T, int64_t>) {
          auto v = node.value_exact<int64_t>();
          if (!v) throw ConfigError(where + ": key '" + key + "' must be an integer");
          if (!in_range(spec, static_cast<double>(*v)))
            throw ConfigError(out_of_range(spec, where, std::to_string(*v), static_cast<double>(*v)));
          cfg.*member = *v;
        } else if constexpr (std::is_same_v<T, bool>) {
          auto v = node.value_exact<bool>();
          if (!v) throw ConfigError(where + ": key '" + key + "' must be true or false");
          cfg.*member = *v;
        } else {
          auto v = node.value_exact<std::string>();
          if (!v) throw ConfigError(where + ": key '" + key + "' must be a string");
          cfg.*member = *v;
        }
      },
      spec.member);
}

void apply_table(SimConfig& cfg, const toml::table& root, const std::string& where) {
  for (const auto& [section, node] : root) {
    const std::string sec(section.str());
    const toml::table* tbl = node.as_table();
    if (!tbl) throw ConfigError(where + ": '" + sec + "' must be a [section] table" + did_you_mean(sec));
    for (const auto& [key, value] : *tbl) {
      const std::string full = sec + "." + std::string(key.str());
      const KeySpec* spec = find_key(full);
      if (!spec) throw ConfigError(where + ": unknown key '" + full + "'" + did_you_mean(full));
      assign(cfg, *spec, value, where);
    }
  }
}

}  // namespace

std::vector<std::string> config_keys() {
  std::vector<std::string> out;
  for (const auto& k : key_table()) out.emplace_back(k.name);
  return out;
}

SimConfig parse_config(const std::string& text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": not valid TOML: " << e.description();
    throw ConfigError(s.str());
  }
  SimConfig cfg;
  apply_table(cfg, root, source_name);
  std::vector<std::string> given_particle_keys;  // bidisperse and monodisperse derive diameter_min/max
  if (const toml::table* t = root["particles"].as_table())
    for (const auto& [key, value] : *t) given_particle_keys.push_back("particles." + std::string(key.str()));
  resolve_particle_sizes(cfg, given_particle_keys, source_name + ": ");
  cfg.validate();
  return cfg;
}

namespace {

// "section.key" -> "value" for each line of a to_toml() text.
std::map<std::string, std::string> toml_lines(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.front() == '[' && line.back() == ']') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out[section + "." + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

}  // namespace

std::string config_differences(const std::string& old_toml, const std::string& new_toml, std::string_view old_name) {
  const auto a = toml_lines(old_toml), b = toml_lines(new_toml);
  std::string diff;
  int shown = 0;
  constexpr int kMaxShown = 5;  // keys named in the message; the rest are counted
  int more = 0;
  for (const auto& [key, value] : b) {
    const auto it = a.find(key);
    const std::string old = it == a.end() ? "(absent)" : it->second;
    if (old == value) continue;
    if (shown++ < kMaxShown)
      diff += (diff.empty() ? "" : ", ") + key + " (" + std::string(old_name) + " " + old + ", now " + value + ")";
    else
      ++more;
  }
  for (const auto& [key, value] : a)
    if (!b.count(key)) diff += (diff.empty() ? "" : ", ") + key + " (only in the " + std::string(old_name) + ")";
  if (more) diff += " and " + std::to_string(more) + " more";
  return diff;
}

SimConfig load_config(const std::string& path) {
  return parse_config(read_file<ConfigError>(path, "config file"), path);
}

void apply_override(SimConfig& cfg, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + assignment + "': expected section.key=value");
  const std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  const KeySpec* spec = find_key(key);
  if (!spec) throw ConfigError("--set: unknown key '" + key + "'" + did_you_mean(key));
  // Bare words for string keys are accepted without quotes: --set run.kernel=avx2
  if (std::holds_alternative<std::string SimConfig::*>(spec->member) && value.find('"') == std::string::npos)
    value = "\"" + value + "\"";
  toml::table t;
  try {
    t = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    throw ConfigError("--set: key '" + key + "': value '" + assignment.substr(eq + 1) + "' is not a TOML value");
  }
  assign(cfg, *spec, *t.get("v"), "--set");
  resolve_particle_sizes(cfg, {key}, "--set: ");
}

double SimConfig::collision_time_smallest_pair() const {
  const double d = min_diameter(*this);
  const double m = particles_density * std::numbers::pi * d * d / 4.0;
  auto tc = [&](double m_eff, double e) {
    const double eta = 2.0 * damping_beta(e) * std::sqrt(m_eff * contact_k_n);  // contact_model.hpp's eta_n
    return std::numbers::pi / std::sqrt(contact_k_n / m_eff - std::pow(eta / (2.0 * m_eff), 2));
  };
  return std::min(tc(0.5 * m, contact_e_p), tc(m, contact_e_w));
}

double SimConfig::tangential_period_smallest_pair() const {
  if (!(contact_k_t > 0.0)) return std::numeric_limits<double>::infinity();
  const double d = min_diameter(*this);
  const double m = particles_density * std::numbers::pi * d * d / 4.0;
  const double m_t = 0.5 * m / 3.0;  // pair m_eff = m/2; the contact point also turns each disk (J = m r^2/2)
  return 2.0 * std::numbers::pi * std::sqrt(m_t / contact_k_t);
}

double SimConfig::rolling_period_smallest_grain() const {
  if (contact_rolling != "sds") return std::numeric_limits<double>::infinity();
  const double d = min_diameter(*this);
  const double m = particles_density * std::numbers::pi * d * d / 4.0;
  return 2.0 * std::numbers::pi * std::sqrt(m / (2.0 * contact_k_r));  // J / R_eff^2 = m / 2 on a wall
}

void SimConfig::validate() const {
  validate_particle_sizes(*this);  // first: its messages name the distribution's own keys
  if (particles_diameter_min > particles_diameter_max)
    throw ConfigError("particles.diameter_min: " + std::to_string(particles_diameter_min) +
                      " exceeds particles.diameter_max " + std::to_string(particles_diameter_max));
  if (silo_orifice_width >= silo_width)
    throw ConfigError("silo.orifice_width: D = " + std::to_string(silo_orifice_width) +
                      " must be smaller than silo.width W = " + std::to_string(silo_width));
  if (silo_hopper_angle > 0.0) {
    // The walls rise from (+-D/2, 0) and meet the side walls at h = (W - D)/2 tan(angle), above the orifice
    // when D < W; h must leave the domain room for the pile above them (the same 5000 d as the pile below).
    const double h = 0.5 * (silo_width - silo_orifice_width) * std::tan(silo_hopper_angle * std::numbers::pi / 180.0);
    if (!(h > 0.0) || h > kMaxDomainHeight)
      throw ConfigError("silo.hopper_angle: " + std::to_string(silo_hopper_angle) +
                        " degrees: the hopper walls rise from the orifice edges (+-D/2, 0) and meet the side walls "
                        "at h = (W - D)/2 tan(angle) = " + std::to_string(h) + " d; they need 0 < h <= " +
                        std::to_string(kMaxDomainHeight) + " d (D < W, a smaller angle or a wider orifice)");
  }
  if (silo_width < 2.0 * particles_diameter_max)
    throw ConfigError("silo.width: narrower than two of the largest grains");
  const double tc = collision_time_smallest_pair();
  if (time_dt > tc / 10.0)
    throw ConfigError("time.dt: " + std::to_string(time_dt) + " exceeds t_c/10 = " + std::to_string(tc / 10.0) +
                      " for the smallest pair (t_c = " + std::to_string(tc) + "); contacts would be unresolved");
  // The same resolution as the normal guard's (t_c is half a normal period, so t_c/10 is 20 steps a period).
  const double tt = tangential_period_smallest_pair();
  if (time_dt > tt / 20.0)
    throw ConfigError("contact.k_t: " + std::to_string(contact_k_t) + " is too stiff for time.dt = " +
                      std::to_string(time_dt) + ": the tangential period of the smallest pair is " + std::to_string(tt) +
                      ", and dt must be at most a 20th of it (" + std::to_string(tt / 20.0) + ")");
  if (contact_rolling != "none" && contact_rolling != "sds")
    throw ConfigError("contact.rolling: \"" + contact_rolling + "\" is neither \"none\" nor \"sds\"");
  const double tr = rolling_period_smallest_grain();
  if (time_dt > tr / 20.0)
    throw ConfigError("contact.k_r: " + std::to_string(contact_k_r) + " is too stiff for time.dt = " +
                      std::to_string(time_dt) + ": the rolling period of the smallest grain on a wall is " +
                      std::to_string(tr) + ", and dt must be at most a 20th of it (" + std::to_string(tr / 20.0) + ")");
  // N must fit: the fill lattice may be tall, but the settled pile must not be absurd.
  const double d_mean = 0.5 * (particles_diameter_min + particles_diameter_max);
  const double settled_height = particles_count * std::numbers::pi * d_mean * d_mean / 4.0 / (0.8 * silo_width);
  if (settled_height > kMaxDomainHeight)
    throw ConfigError("particles.count: N = " + std::to_string(particles_count) +
                      " does not fit: the settled pile would be ~" + std::to_string(settled_height) +
                      " d tall in a silo of width " + std::to_string(silo_width) + " (limit 5000 d)");
  if (fill_min_steps > fill_max_steps)
    throw ConfigError("fill.min_steps: exceeds fill.max_steps");
  if (run_kernel.empty()) throw ConfigError("run.kernel: must name a kernel or be \"auto\"");
  if (fill_protocol != "dense" && fill_protocol != "drop")
    throw ConfigError("fill.protocol: \"" + fill_protocol + "\" is neither \"dense\" nor \"drop\"");
  if (clog_enabled && !(silo_orifice_width > 0.0))
    throw ConfigError("clog.enabled: clogging needs an open orifice (silo.orifice_width > 0)");
  if (clog_kick_max < clog_kick_speed)
    throw ConfigError("clog.kick_max: " + std::to_string(clog_kick_max) + " is below clog.kick_speed = " +
                      std::to_string(clog_kick_speed) + " (the kicks grow from kick_speed up to kick_max)");
  if (clog_enabled && clog_window < 10.0 * time_dt)
    throw ConfigError("clog.window: " + std::to_string(clog_window) + " is shorter than 10 time steps (time.dt = " +
                      std::to_string(time_dt) + ")");
}

std::string SimConfig::to_toml() const {
  toml::table root;
  for (const auto& k : key_table()) {
    const std::string name = k.name;
    const auto dot = name.find('.');
    const std::string sec = name.substr(0, dot), key = name.substr(dot + 1);
    if (!root.contains(sec)) root.insert(sec, toml::table{});
    toml::table& t = *root[sec].as_table();
    std::visit([&](auto member) { t.insert(key, this->*member); }, k.member);
  }
  std::ostringstream s;
  s << root << "\n";
  return s.str();
}

}  // namespace dem
