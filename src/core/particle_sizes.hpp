// Owns: the grain-size distributions' arithmetic (particles.distribution): each one's keys and checks, its
// smallest, largest and number-mean diameter, and resolving particles.diameter_min/max to its bounds.
// Not here: drawing diameters (engine/insertion.cpp), the key table (core/config.cpp).
#pragma once
#include <string>
#include <vector>

namespace dem {

struct SimConfig;

// particles.distribution: "uniform" (in [diameter_min, diameter_max]), "bidisperse" (diameter_small with the
// number fraction fraction_small, else diameter_large), "gaussian" (gaussian_mean, gaussian_sd, truncated to
// [diameter_min, diameter_max] by rejection), "monodisperse" (every grain particles.diameter).
enum class SizeDistribution { kUniform, kBidisperse, kGaussian, kMonodisperse };

// Throws ConfigError naming particles.distribution for an unknown name.
SizeDistribution size_distribution_of(const SimConfig& cfg);

// The distribution's smallest and largest possible diameter [d] (for the time-step guard, the cell size, the
// contact cutoffs and the fill lattice), from its own keys: after resolve_particle_sizes these are
// particles.diameter_min and particles.diameter_max for every distribution.
double min_diameter(const SimConfig& cfg);
double max_diameter(const SimConfig& cfg);
// The number mean of the drawn diameters [d] (the d of the inertial number; summary.json mean_diameter):
// uniform (min + max)/2; bidisperse f d_small + (1 - f) d_large; monodisperse d; gaussian the truncated
// normal's mean mu + sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)), a, b = (min - mu)/sd, (max - mu)/sd.
double mean_diameter(const SimConfig& cfg);
// Gaussian: the probability that one draw of N(mu, sd) falls in [diameter_min, diameter_max] (the
// rejection's acceptance rate).
double gaussian_acceptance(const SimConfig& cfg);

// Sets particles.diameter_min/max to the bounds of a bidisperse or monodisperse distribution (uniform and
// gaussian take them as given). `given` names the particles.* keys the input set explicitly (a file's keys,
// or the one key of a --set): diameter_min or diameter_max given with a value other than the derived one is
// a ConfigError naming it (the distribution's own keys set them), prefixed with `where`.
void resolve_particle_sizes(SimConfig& cfg, const std::vector<std::string>& given, const std::string& where);

// The checks across the particles.* keys (called first by SimConfig::validate): a known distribution, its
// own keys consistent (small < large, sd > 0, a truncation window that accepts draws), the keys of the other
// distributions at their defaults, and diameter_min/max resolved. Throws ConfigError naming the key.
void validate_particle_sizes(const SimConfig& cfg);

}  // namespace dem
