// Owns: the random fill (grains on a jittered lattice, one per box, so none overlap) and the re-insertion
// of exited grains into a band above the pile. The RNG is passed in. Not here: settling (simulation.cpp).
#pragma once
#include <stdexcept>
#include "core/errors.hpp"
#include "engine/particles.hpp"
#include "core/rng.hpp"

namespace dem {

struct SimConfig;


// One grain's diameter [d] from particles.distribution (core/particle_sizes.hpp), from `rng`:
// uniform: rng.uniform(diameter_min, diameter_max), one draw (the fill before the distributions, bit for bit);
// bidisperse: diameter_small if one uniform draw is below fraction_small, else diameter_large;
// gaussian: gaussian_mean + gaussian_sd z, z a standard normal by Box-Muller from two uniform draws (the second
// normal of the pair is discarded, so no state is carried between grains), redrawn until it lies in
// [diameter_min, diameter_max] (rejection: exactly the truncated normal);
// monodisperse: particles.diameter, no draw.
double draw_diameter(const SimConfig& cfg, Rng& rng);

// Places cfg.particles_count grains (diameters from draw_diameter) row by row from the base, the top
// row's places chosen at random; returns them at rest. fill.protocol "drop": square boxes of edge d_max + gap,
// each grain at a random point of its box; "dense": a hexagonal lattice of spacing s = d_max + gap (rows of
// per_row and per_row - 1 sites, centred), each grain at a random point within (s - d)/2 of its site.
// Either way no two grains overlap.
ParticleArrays random_fill(const SimConfig& cfg, Rng& rng);

// Moves grain i to a random free spot in the band [y_lo, y_lo + height], |x| <= W/2 - r, at rest; it keeps
// its diameter (and so its mass), whatever the distribution.
// Throws InsertionError after max_attempts tries (an insertion is never an overlap).
void reinsert_grain(ParticleArrays& p, std::size_t i, double half_width, double y_lo, double height,
                    int64_t max_attempts, double d_max, Rng& rng);

}  // namespace dem
