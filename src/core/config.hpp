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

struct SimConfig {
  // [silo] geometry [d]
  double silo_width = 40.0;           // W: side walls at x = +-W/2
  double silo_orifice_width = 14.0;   // D: base open for |x| < D/2
  double silo_exit_depth = 5.0;       // grains below y = -exit_depth have left the silo
  double silo_hopper_angle = 0.0;     // [deg] each base half rises from (+-D/2, 0) at this angle; 0: flat base
  // [particles]
  int64_t particles_count = 2150;     // N
  double particles_diameter_min = 0.9;  // [d] diameters uniform in [min, max]
  double particles_diameter_max = 1.1;
  double particles_density = 1.0;     // rho [per unit area]
  // [contact] linear spring-dashpot, k_t = 0
  double contact_k_n = 1e6;           // normal stiffness [rho g d]
  double contact_e_p = 0.9;           // grain-grain restitution
  double contact_e_w = 0.9;           // grain-wall restitution
  double contact_mu_p = 0.4;          // grain-grain Coulomb friction
  double contact_mu_w = 0.4;          // grain-wall Coulomb friction
  double contact_eta_t_ratio = 0.5;   // eta_t = ratio * eta_n (LAMMPS's usual gamma_t = gamma_n/2)
  bool contact_clip_normal = false;   // clip F_n at 0 (off: restitution exactly e)
  double contact_k_t = 0.0;           // tangential spring [rho g d]; 0: the paper's viscous law, > 0: with history
  std::string contact_rolling = "none";  // rolling resistance: "none" (disks roll freely) or "sds" (LAMMPS's)
  double contact_k_r = 5e5;           // rolling spring [rho g d] (k_n / 2, docs/MODEL.md "Rolling resistance")
  double contact_gamma_r = 400.0;     // rolling damping [rho d sqrt(g d)]
  double contact_mu_r = 0.1;          // rolling friction: torque at most mu_r |F_n| R_eff
  // [time]
  double time_dt = 1e-4;              // [sqrt(d/g)]; t_c/20 for mean disks
  double time_gravity = 1.0;          // g, along -y
  // [fill]
  double fill_ke_threshold = 1e-4;    // settled when mean kinetic energy per grain < this [rho g d^3]
  int64_t fill_min_steps = 20000;     // never call the pile settled before this
  int64_t fill_max_steps = 2000000;   // the fill fails (exit 1) if it has not settled by then
  int64_t fill_check_every = 1000;    // steps between settling checks
  double fill_lattice_gap = 0.02;     // [d] extra spacing of the initial lattice beyond d_max
  std::string fill_protocol = "dense";  // "dense" or "drop" (run/fill.hpp): how the pile is built and settled
  double fill_gravity_boost = 10.0;   // dense: gravity factor while the grains fall
  int64_t fill_boost_steps = 0;       // dense: steps at the boosted gravity; 0: 1.3 x the free fall of the fill's top
  int64_t fill_ramp_steps = 5000;     // dense: then a linear ramp back to time.gravity over this many steps
  double fill_restitution = 0.1;      // dense: e_p and e_w during the fill (the run's apply from the opening)
  double fill_damping = 5.0;          // dense: from the end of the boost on, velocities decay at this rate [1/sqrt(d/g)]
  // [insertion]
  double insertion_band_gap = 1.0;    // [d] band starts this far above the settled pile top
  double insertion_band_height = 30.0;  // [d] tall enough never to run out of free spots (docs/MODEL.md)
  int64_t insertion_max_attempts = 10000;  // random x/y tries before an insertion is an error
  // [neighbor]
  double neighbor_skin = 0.2;         // [d] Verlet skin; rebuild when max displacement > skin/2
  // [run]
  int64_t run_seed = 1;
  int64_t run_transient_steps = 50000;  // after opening, before recording (discharge steady, docs/MODEL.md)
  int64_t run_steps = 100000;         // recorded steps
  std::string run_kernel = "auto";    // contact kernel name, or auto
  int64_t run_threads = 1;            // OpenMP threads of one member
  int64_t run_progress_every = 10000; // steps between progress lines when not on a terminal
  int64_t run_checkpoint_every = 0;   // steps between checkpoints; 0: about every 10 min of wall time
  int64_t run_max_overlap_check_every = 1000;  // steps between physics-guard scans
  double run_max_overlap = 0.05;      // [d] an overlap above this stops the run (guard)
  // [analysis]
  int64_t analysis_sample_every = 100;  // steps between coarse-graining samples
  double analysis_bin_width = 1.0;    // [d] w
  int64_t analysis_min_samples = 20;  // a bin with fewer particle samples is untrusted (NaN)
  double analysis_y_max = 0.0;        // [d] top of the analysis grid; 0: settled pile top
  // [output]
  int64_t output_snapshot_every = 0;  // steps between snapshots (VTK); 0: none
  // [clog] clogging and avalanches (run/clog_detector.hpp; docs/MODEL.md "Clogging"); off: none of it runs
  bool clog_enabled = false;
  double clog_window = 2.0;           // [sqrt(d/g)] no exit for this long, and the region at rest: a clog
  double clog_ke_threshold = 1e-3;    // [rho g d^3] "at rest": mean kinetic energy per grain of the region below this
  double clog_region = 1.0;           // [d] the region: centres within D/2 + this of the orifice centre, above -d_max
  double clog_kick_speed = 0.5;       // [sqrt(g d)] the unclogging kick: each region grain gets a random velocity
                                      // uniform in the disk of this radius (from the run's RNG)
  double clog_kick_growth = 2.0;      // each further kick of the same clog is this many times faster ...
  double clog_kick_max = 8.0;         // [sqrt(g d)] ... up to this speed
  int64_t clog_max_kicks = 6;         // kicks before the region's grains are moved to the top instead; 0: never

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
