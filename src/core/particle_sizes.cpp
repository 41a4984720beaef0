// Owns: the size distributions' bounds, number means, resolution and checks (particle_sizes.hpp).
// Not here: the draws (engine/insertion.cpp draw_diameter), the keys' table rows (core/config_table.cpp).
#include "core/particle_sizes.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "core/config.hpp"

namespace dem {
namespace {

// [1] the gaussian's rejection must accept at least this fraction of its normal draws: below, a grain costs
// over 100 draws and the truncation window, not the Gaussian, sets the distribution.
constexpr double kMinGaussianAcceptance = 0.01;

struct DistributionName {
  const char* name;
  SizeDistribution kind;
};
constexpr DistributionName kDistributions[] = {{"uniform", SizeDistribution::kUniform},
                                               {"bidisperse", SizeDistribution::kBidisperse},
                                               {"gaussian", SizeDistribution::kGaussian},
                                               {"monodisperse", SizeDistribution::kMonodisperse}};

const char* name_of(SizeDistribution kind) {
  for (const auto& d : kDistributions)
    if (d.kind == kind) return d.name;
  return "?";
}

// The keys only one distribution reads; the others must leave them at their defaults.
struct OwnKey {
  const char* name;
  double SimConfig::*member;
  SizeDistribution owner;
};
constexpr OwnKey kOwnKeys[] = {
    {"particles.diameter_small", &SimConfig::particles_diameter_small, SizeDistribution::kBidisperse},
    {"particles.diameter_large", &SimConfig::particles_diameter_large, SizeDistribution::kBidisperse},
    {"particles.fraction_small", &SimConfig::particles_fraction_small, SizeDistribution::kBidisperse},
    {"particles.gaussian_mean", &SimConfig::particles_gaussian_mean, SizeDistribution::kGaussian},
    {"particles.gaussian_sd", &SimConfig::particles_gaussian_sd, SizeDistribution::kGaussian},
    {"particles.diameter", &SimConfig::particles_diameter, SizeDistribution::kMonodisperse},
};

std::string num(double v) { return std::to_string(v); }

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }
double normal_pdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }

bool bounds_derived(SizeDistribution kind) {
  return kind == SizeDistribution::kBidisperse || kind == SizeDistribution::kMonodisperse;
}

// diameter_min or diameter_max (`key`, holding `value`) against the bound the distribution derives.
void check_derived_bound(const SimConfig& cfg, const std::string& key, double value, double derived,
                         const std::string& where) {
  if (value == derived) return;
  const bool mono = size_distribution_of(cfg) == SizeDistribution::kMonodisperse;
  const std::string from = mono ? "particles.diameter" : key == "particles.diameter_min" ? "particles.diameter_small"
                                                                                          : "particles.diameter_large";
  throw ConfigError(where + key + " = " + num(value) + " conflicts with particles.distribution = \"" +
                    name_of(size_distribution_of(cfg)) + "\", which sets it from " + from + " = " + num(derived) +
                    ": leave " + key + " out (or set " + from + ")");
}

}  // namespace

SizeDistribution size_distribution_of(const SimConfig& cfg) {
  for (const auto& d : kDistributions)
    if (cfg.particles_distribution == d.name) return d.kind;
  throw ConfigError("particles.distribution: \"" + cfg.particles_distribution +
                    "\" is none of \"uniform\", \"bidisperse\", \"gaussian\", \"monodisperse\"");
}

double min_diameter(const SimConfig& cfg) {
  switch (size_distribution_of(cfg)) {
    case SizeDistribution::kBidisperse: return cfg.particles_diameter_small;
    case SizeDistribution::kMonodisperse: return cfg.particles_diameter;
    default: return cfg.particles_diameter_min;
  }
}

double max_diameter(const SimConfig& cfg) {
  switch (size_distribution_of(cfg)) {
    case SizeDistribution::kBidisperse: return cfg.particles_diameter_large;
    case SizeDistribution::kMonodisperse: return cfg.particles_diameter;
    default: return cfg.particles_diameter_max;
  }
}

double gaussian_acceptance(const SimConfig& cfg) {
  const double mu = cfg.particles_gaussian_mean, sd = cfg.particles_gaussian_sd;
  return normal_cdf((cfg.particles_diameter_max - mu) / sd) - normal_cdf((cfg.particles_diameter_min - mu) / sd);
}

double mean_diameter(const SimConfig& cfg) {
  switch (size_distribution_of(cfg)) {
    case SizeDistribution::kUniform: return 0.5 * (cfg.particles_diameter_min + cfg.particles_diameter_max);
    case SizeDistribution::kBidisperse:
      return cfg.particles_fraction_small * cfg.particles_diameter_small +
             (1.0 - cfg.particles_fraction_small) * cfg.particles_diameter_large;
    case SizeDistribution::kMonodisperse: return cfg.particles_diameter;
    case SizeDistribution::kGaussian: break;
  }
  const double mu = cfg.particles_gaussian_mean, sd = cfg.particles_gaussian_sd;
  const double a = (cfg.particles_diameter_min - mu) / sd, b = (cfg.particles_diameter_max - mu) / sd;
  return mu + sd * (normal_pdf(a) - normal_pdf(b)) / gaussian_acceptance(cfg);
}

void resolve_particle_sizes(SimConfig& cfg, const std::vector<std::string>& given, const std::string& where) {
  if (!bounds_derived(size_distribution_of(cfg))) return;
  const double lo = min_diameter(cfg), hi = max_diameter(cfg);
  for (const std::string& key : given) {
    if (key == "particles.diameter_min") check_derived_bound(cfg, key, cfg.particles_diameter_min, lo, where);
    if (key == "particles.diameter_max") check_derived_bound(cfg, key, cfg.particles_diameter_max, hi, where);
  }
  cfg.particles_diameter_min = lo;
  cfg.particles_diameter_max = hi;
}

void validate_particle_sizes(const SimConfig& cfg) {
  const SizeDistribution kind = size_distribution_of(cfg);
  const SimConfig defaults;
  for (const auto& k : kOwnKeys)
    if (k.owner != kind && cfg.*k.member != defaults.*k.member)
      throw ConfigError(std::string(k.name) + " = " + num(cfg.*k.member) + " is a key of particles.distribution = \"" +
                        name_of(k.owner) + "\", but the distribution is \"" + name_of(kind) +
                        "\": set particles.distribution, or leave the key out");
  if (kind == SizeDistribution::kBidisperse && !(cfg.particles_diameter_small < cfg.particles_diameter_large))
    throw ConfigError("particles.diameter_small: " + num(cfg.particles_diameter_small) +
                      " must be smaller than particles.diameter_large = " + num(cfg.particles_diameter_large) +
                      " (one diameter: particles.distribution = \"monodisperse\")");
  if (kind == SizeDistribution::kGaussian) {
    if (!(cfg.particles_gaussian_sd > 0.0))
      throw ConfigError("particles.gaussian_sd: " + num(cfg.particles_gaussian_sd) +
                        " must be above 0 (one diameter: particles.distribution = \"monodisperse\")");
    if (!(cfg.particles_diameter_min < cfg.particles_diameter_max))
      throw ConfigError("particles.diameter_min: the gaussian is truncated to [particles.diameter_min, "
                        "particles.diameter_max], which must be an interval (min < max), not " +
                        num(cfg.particles_diameter_min) + " .. " + num(cfg.particles_diameter_max));
    const double accepted = gaussian_acceptance(cfg);
    if (!(accepted >= kMinGaussianAcceptance))
      throw ConfigError("particles.gaussian_mean: N(" + num(cfg.particles_gaussian_mean) + ", " +
                        num(cfg.particles_gaussian_sd) + "^2) falls in the truncation [particles.diameter_min, "
                        "particles.diameter_max] = [" + num(cfg.particles_diameter_min) + ", " +
                        num(cfg.particles_diameter_max) + "] with probability " + num(accepted) + ", below " +
                        num(kMinGaussianAcceptance) + ": move the mean into the window or widen it");
  }
  if (bounds_derived(kind)) {  // a SimConfig built in code without resolve_particle_sizes
    check_derived_bound(cfg, "particles.diameter_min", cfg.particles_diameter_min, min_diameter(cfg), "");
    check_derived_bound(cfg, "particles.diameter_max", cfg.particles_diameter_max, max_diameter(cfg), "");
  }
}

}  // namespace dem
