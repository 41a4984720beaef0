// Owns: SimConfig (every parameter of docs/MODEL.md, named as there), its defaults, TOML parsing,
// --set overrides, validation, and writing the resolved config. Not here: what the parameters do.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"

namespace dem {

// Each member's meaning, unit and range are its row of the key table (src/core/config_table.cpp key_table(), listed by
// `silodem config keys`), the one place they are written: member `section_key` is key "section.key". The values
// here are the defaults; a comment says why a default is what it is.
struct SimConfig {
  // [silo]
  double silo_width = 40.0;
  double silo_orifice_width = 14.0;
  double silo_exit_depth = 5.0;
  double silo_hopper_angle = 0.0;
  // [particles]
  int64_t particles_count = 2150;
  double particles_diameter_min = 0.9;
  double particles_diameter_max = 1.1;
  double particles_density = 1.0;
  // particles.distribution (core/particle_sizes.hpp): bidisperse and monodisperse set diameter_min/max to their
  // smallest and largest diameter when the config is read.
  std::string particles_distribution = "uniform";
  double particles_diameter_small = 0.84;  // ratio 1.38, near the 1.4 of 2-D studies, number mean 1 at fraction 0.5
  double particles_diameter_large = 1.16;
  double particles_fraction_small = 0.5;
  double particles_gaussian_mean = 1.0;
  double particles_gaussian_sd = 0.1;
  double particles_diameter = 1.0;
  // [contact]
  double contact_k_n = 1e6;
  double contact_e_p = 0.9;
  double contact_e_w = 0.9;
  double contact_mu_p = 0.4;
  double contact_mu_w = 0.4;
  double contact_eta_t_ratio = 0.5;   // LAMMPS's usual gamma_t = gamma_n/2
  bool contact_clip_normal = false;
  double contact_k_t = 0.0;           // the paper's viscous law
  std::string contact_rolling = "none";  // disks roll freely, as in the paper
  double contact_k_r = 5e5;           // k_n / 2 (docs/MODEL.md "Rolling resistance")
  double contact_gamma_r = 400.0;     // damping ratio 0.45 for a disk on a wall (docs/MODEL.md)
  double contact_mu_r = 0.1;          // a lone disk holds on an incline up to atan(mu_r) = 5.7 deg
  // [time]
  double time_dt = 1e-4;              // t_c/20 for mean disks at the default k_n
  double time_gravity = 1.0;
  // [fill]
  double fill_ke_threshold = 1e-4;
  int64_t fill_min_steps = 20000;
  int64_t fill_max_steps = 2000000;
  int64_t fill_check_every = 1000;
  double fill_lattice_gap = 0.02;
  std::string fill_protocol = "dense";  // run/fill.hpp
  double fill_gravity_boost = 10.0;
  int64_t fill_boost_steps = 0;
  int64_t fill_ramp_steps = 5000;
  double fill_restitution = 0.1;
  double fill_damping = 5.0;
  // [insertion]
  double insertion_band_gap = 1.0;
  double insertion_band_height = 30.0;  // tall enough never to run out of free spots (docs/MODEL.md)
  int64_t insertion_max_attempts = 10000;
  // [neighbor]
  double neighbor_skin = 0.2;
  // [run]
  int64_t run_seed = 1;
  int64_t run_transient_steps = 50000;  // the discharge is steady by then (docs/MODEL.md)
  int64_t run_steps = 100000;
  std::string run_kernel = "auto";
  int64_t run_threads = 1;
  int64_t run_progress_every = 10000;
  int64_t run_checkpoint_every = 0;
  int64_t run_max_overlap_check_every = 1000;
  double run_max_overlap = 0.05;
  // [analysis]
  int64_t analysis_sample_every = 100;
  double analysis_bin_width = 1.0;
  int64_t analysis_min_samples = 20;
  double analysis_y_max = 0.0;
  // [output]
  int64_t output_snapshot_every = 0;
  // [clog] clogging and avalanches (run/clog_detector.hpp; docs/MODEL.md "Clogging"); off: none of it runs
  bool clog_enabled = false;
  double clog_window = 2.0;
  double clog_ke_threshold = 1e-3;
  double clog_region = 1.0;
  double clog_kick_speed = 0.5;
  double clog_kick_growth = 2.0;
  double clog_kick_max = 8.0;
  int64_t clog_max_kicks = 6;

  // Derived checks against docs/MODEL.md (dt vs t_c, D < W, N fits); throws ConfigError naming the key.
  void validate() const;
  // Collision time of the smallest pair: t_c = pi / sqrt(k_n/m_eff - (eta_n/(2 m_eff))^2).
  double collision_time_smallest_pair() const;
  // Period of the tangential spring's oscillation for the smallest pair, rotation included (contact.k_t > 0):
  // 2 pi sqrt(m_t / k_t) with m_t = m_eff / 3 (disks, J = m r^2 / 2; docs/MODEL.md). Infinite at k_t = 0.
  double tangential_period_smallest_pair() const;
  // Period of the rolling spring's oscillation for the smallest grain on a wall, the stiffest case (contact.rolling
  // = "sds"): 2 pi sqrt(m / (2 k_r)) (R_eff = r, J = m r^2 / 2; docs/MODEL.md). Infinite without rolling.
  double rolling_period_smallest_grain() const;
  std::string to_toml() const;  // every key, resolved
};

// Reads `path` (TOML); unknown keys, wrong types and out-of-range values throw ConfigError.
// The keys two resolved configs (to_toml() texts) differ in, for an error message: "run.seed (checkpoint 1,
// now 2), contact.mu_p (...)" naming at most five and counting the rest; `old_name` labels the first text.
// Empty when they hold the same keys and values.
std::string config_differences(const std::string& old_toml, const std::string& new_toml, std::string_view old_name);

SimConfig load_config(const std::string& path);
SimConfig parse_config(const std::string& toml_text, const std::string& source_name);
// Applies one "section.key=value" override (value in TOML syntax: 14, 1e-4, true, "avx2").
void apply_override(SimConfig& cfg, const std::string& assignment);
// Every key as "section.key", in file order (for did-you-mean and docs).
std::vector<std::string> config_keys();

}  // namespace dem
