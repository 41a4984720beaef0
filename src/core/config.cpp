// Owns: the table of config keys (name, member, range, unit, meaning), parsing and validation of SimConfig.
// Not here: the table's listing (config_keys.cpp), what the keys do in the model (docs/MODEL.md).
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
using config_detail::kBelowHi;
using config_detail::key_table;
using config_detail::KeySpec;
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxDomainHeight = 5000.0;  // [d] the tallest pile (or hopper) validate() accepts

}  // namespace

const std::vector<KeySpec>& config_detail::key_table() {
  static const std::vector<KeySpec> table = {
      {"silo.width", &SimConfig::silo_width, 2.0, 1e5, "d",
       "W: silo width, side walls at x = +-W/2"},
      {"silo.orifice_width", &SimConfig::silo_orifice_width, 0.0, 1e5, "d",
       "D: orifice width, the base is open for |x| < D/2"},
      {"silo.exit_depth", &SimConfig::silo_exit_depth, 1.0, 1e3, "d",
       "grains below y = -exit_depth have left the silo and are reinserted"},
      {"silo.hopper_angle", &SimConfig::silo_hopper_angle, 0.0, 90.0, "deg",
       "wedge hopper: each half of the base rises from the orifice edge (+-D/2, 0) at this angle above the "
       "horizontal to the side wall; 0: the flat base", kBelowHi},
      {"particles.count", &SimConfig::particles_count, 1, 1e8, "1",
       "N: number of grains"},
      {"particles.diameter_min", &SimConfig::particles_diameter_min, 0.1, 10.0, "d",
       "smallest diameter; diameters uniform in [min, max]"},
      {"particles.diameter_max", &SimConfig::particles_diameter_max, 0.1, 10.0, "d",
       "largest diameter"},
      {"particles.density", &SimConfig::particles_density, 1e-6, 1e6, "rho",
       "grain density per unit area"},
      {"particles.distribution", &SimConfig::particles_distribution, 0, 0, "name",
       "grain sizes: \"uniform\" in [diameter_min, diameter_max], \"bidisperse\" (diameter_small, diameter_large, "
       "fraction_small), \"gaussian\" (gaussian_mean, gaussian_sd, truncated to [diameter_min, diameter_max]) or "
       "\"monodisperse\" (diameter); bidisperse and monodisperse set diameter_min/max to their extremes"},
      {"particles.diameter_small", &SimConfig::particles_diameter_small, 0.1, 10.0, "d",
       "bidisperse: the small diameter (below diameter_large)"},
      {"particles.diameter_large", &SimConfig::particles_diameter_large, 0.1, 10.0, "d",
       "bidisperse: the large diameter, the largest grain (cell size, contact cutoffs, fill lattice)"},
      {"particles.fraction_small", &SimConfig::particles_fraction_small, 0.0, 1.0, "1",
       "bidisperse: number fraction of small grains (each grain small with this probability)"},
      {"particles.gaussian_mean", &SimConfig::particles_gaussian_mean, 0.1, 10.0, "d",
       "gaussian: mean of the normal distribution before truncation"},
      {"particles.gaussian_sd", &SimConfig::particles_gaussian_sd, 0.0, 10.0, "d",
       "gaussian: standard deviation before truncation (> 0); draws outside [diameter_min, diameter_max] are "
       "redrawn"},
      {"particles.diameter", &SimConfig::particles_diameter, 0.1, 10.0, "d",
       "monodisperse: every grain's diameter"},
      {"contact.k_n", &SimConfig::contact_k_n, 1.0, 1e12, "rho g d",
       "normal spring stiffness of the linear spring-dashpot"},
      {"contact.e_p", &SimConfig::contact_e_p, 1e-3, 1.0, "1",
       "grain-grain restitution coefficient"},
      {"contact.e_w", &SimConfig::contact_e_w, 1e-3, 1.0, "1",
       "grain-wall restitution coefficient"},
      {"contact.mu_p", &SimConfig::contact_mu_p, 0.0, 10.0, "1",
       "grain-grain Coulomb friction coefficient"},
      {"contact.mu_w", &SimConfig::contact_mu_w, 0.0, 10.0, "1",
       "grain-wall Coulomb friction coefficient"},
      {"contact.eta_t_ratio", &SimConfig::contact_eta_t_ratio, 0.0, 100.0, "1",
       "tangential damping as a fraction of the normal one (eta_t = ratio eta_n)"},
      {"contact.clip_normal", &SimConfig::contact_clip_normal, 0, 1, "bool",
       "clip the normal force at 0 (off: restitution exactly e)"},
      {"contact.k_t", &SimConfig::contact_k_t, 0.0, 1e12, "rho g d",
       "tangential spring stiffness with contact history (Cundall-Strack); 0: the paper's viscous law"},
      {"contact.rolling", &SimConfig::contact_rolling, 0, 0, "name",
       "rolling resistance: \"none\" (disks roll freely) or \"sds\" (spring-dashpot-slider, LAMMPS pair granular's "
       "rolling sds; walls too, with the same k_r, gamma_r, mu_r)"},
      {"contact.k_r", &SimConfig::contact_k_r, 1e-6, 1e12, "rho g d",
       "sds: rolling spring stiffness (force per rolling displacement R_eff dtheta)"},
      {"contact.gamma_r", &SimConfig::contact_gamma_r, 0.0, 1e9, "rho d sqrt(g d)",
       "sds: rolling damping (force per rolling velocity R_eff (omega_i - omega_j))"},
      {"contact.mu_r", &SimConfig::contact_mu_r, 0.0, 10.0, "1",
       "sds: rolling friction coefficient, the rolling torque at most mu_r |F_n| R_eff (a lone disk holds on an "
       "incline up to atan(mu_r))"},
      {"time.dt", &SimConfig::time_dt, 1e-9, 1.0, "sqrt(d/g)",
       "time step (t_c/20 for mean disks by default)"},
      {"time.gravity", &SimConfig::time_gravity, 0.0, 1e3, "g",
       "gravity along -y"},
      {"fill.ke_threshold", &SimConfig::fill_ke_threshold, 0.0, 1e6, "rho g d^3",
       "the pile is settled when the mean kinetic energy per grain is below this"},
      {"fill.min_steps", &SimConfig::fill_min_steps, 0, 1e12, "steps",
       "never call the pile settled before this many steps"},
      {"fill.max_steps", &SimConfig::fill_max_steps, 1, 1e12, "steps",
       "the fill fails (exit 1) if it has not settled by then"},
      {"fill.check_every", &SimConfig::fill_check_every, 1, 1e9, "steps",
       "steps between settling checks"},
      {"fill.lattice_gap", &SimConfig::fill_lattice_gap, 0.0, 10.0, "d",
       "extra spacing of the initial lattice beyond d_max"},
      {"fill.protocol", &SimConfig::fill_protocol, 0, 0, "name",
       "how the pile is built and settled: \"dense\" (boosted gravity, low restitution, damping) or \"drop\""},
      {"fill.gravity_boost", &SimConfig::fill_gravity_boost, 1.0, 100.0, "1",
       "dense fill: gravity factor while the grains fall"},
      {"fill.boost_steps", &SimConfig::fill_boost_steps, 0, 1e12, "steps",
       "dense fill: steps at the boosted gravity; 0: 1.3 x the free fall of the fill's top"},
      {"fill.ramp_steps", &SimConfig::fill_ramp_steps, 0, 1e12, "steps",
       "dense fill: linear ramp back to time.gravity over this many steps"},
      {"fill.restitution", &SimConfig::fill_restitution, 1e-3, 1.0, "1",
       "dense fill: e_p and e_w during the fill (the run's values apply from the opening)"},
      {"fill.damping", &SimConfig::fill_damping, 0.0, 1e3, "1/sqrt(d/g)",
       "dense fill: rate at which velocities decay from the end of the boost on"},
      {"insertion.band_gap", &SimConfig::insertion_band_gap, 0.0, 1e4, "d",
       "the insertion band starts this far above the settled pile top"},
      {"insertion.band_height", &SimConfig::insertion_band_height, 1.0, 1e5, "d",
       "height of the insertion band"},
      {"insertion.max_attempts", &SimConfig::insertion_max_attempts, 1, 1e9, "1",
       "random tries for a free spot before an insertion is an error"},
      {"neighbor.skin", &SimConfig::neighbor_skin, 0.01, 5.0, "d",
       "Verlet skin; the list is rebuilt when a grain has moved more than skin/2"},
      {"run.seed", &SimConfig::run_seed, 0, 9.2e18, "1",
       "random seed (fill positions, diameters, insertions)"},
      {"run.transient_steps", &SimConfig::run_transient_steps, 0, 1e12, "steps",
       "steps after opening the orifice, before recording"},
      {"run.steps", &SimConfig::run_steps, 0, 1e12, "steps",
       "recorded steps"},
      {"run.kernel", &SimConfig::run_kernel, 0, 0, "name",
       "contact kernel (silodem kernels lists them), or auto"},
      {"run.threads", &SimConfig::run_threads, 1, 1024, "1",
       "OpenMP threads of one run"},
      {"run.progress_every", &SimConfig::run_progress_every, 1, 1e12, "steps",
       "steps between progress lines when not on a terminal"},
      {"run.checkpoint_every", &SimConfig::run_checkpoint_every, 0, 1e12, "steps",
       "steps between checkpoints; 0: about every 10 minutes of wall time"},
      {"run.max_overlap_check_every", &SimConfig::run_max_overlap_check_every, 1, 1e12, "steps",
       "steps between physics-guard scans"},
      {"run.max_overlap", &SimConfig::run_max_overlap, 1e-6, 1.0, "d",
       "an overlap above this stops the run (physics guard)"},
      {"analysis.sample_every", &SimConfig::analysis_sample_every, 1, 1e12, "steps",
       "steps between coarse-graining samples"},
      {"analysis.bin_width", &SimConfig::analysis_bin_width, 0.05, 100.0, "d",
       "coarse-graining bin width w"},
      {"analysis.min_samples", &SimConfig::analysis_min_samples, 1, 1e12, "1",
       "a bin with fewer grain-samples is untrusted (NaN)"},
      {"analysis.y_max", &SimConfig::analysis_y_max, 0.0, 1e6, "d",
       "top of the analysis grid; 0: the settled pile top"},
      {"output.snapshot_every", &SimConfig::output_snapshot_every, 0, 1e12, "steps",
       "recorded steps between VTK snapshots; 0: none"},
      {"clog.enabled", &SimConfig::clog_enabled, 0, 1, "bool",
       "detect clogs, break them with a kick, record avalanches.csv and clogs.csv (docs/MODEL.md Clogging)"},
      {"clog.window", &SimConfig::clog_window, 1e-3, 1e4, "sqrt(d/g)",
       "a clog: no grain has exited for this long and the region is at rest; also the wait after each kick"},
      {"clog.ke_threshold", &SimConfig::clog_ke_threshold, 1e-12, 1e3, "rho g d^3",
       "the region is at rest when the mean translational kinetic energy per grain in it is below this"},
      {"clog.region", &SimConfig::clog_region, 0.0, 1e3, "d",
       "the region watched and kicked: grain centres within D/2 + this of the orifice centre, above y = -d_max"},
      {"clog.kick_speed", &SimConfig::clog_kick_speed, 1e-6, 1e3, "sqrt(g d)",
       "the unclogging kick: each region grain gets a random velocity (the run's RNG) uniform in the disk of this "
       "radius"},
      {"clog.kick_growth", &SimConfig::clog_kick_growth, 1.0, 100.0, "1",
       "each further kick of the same clog (the arch held) is this many times faster than the one before"},
      {"clog.kick_max", &SimConfig::clog_kick_max, 1e-6, 1e3, "sqrt(g d)",
       "the kicks' speed stops growing here"},
      {"clog.max_kicks", &SimConfig::clog_max_kicks, 0, 1e6, "1",
       "kicks a clog gets; if it still holds, the region's grains are moved to the top instead; 0: kicks only"},
  };
  return table;
}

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
