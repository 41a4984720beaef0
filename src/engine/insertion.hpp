// Owns: the random fill (grains on a jittered lattice, one per box, so none overlap) and the re-insertion
// of exited grains into a band above the pile. The RNG is passed in. Not here: settling (simulation.cpp).
#pragma once
#include <stdexcept>
#include "core/errors.hpp"
#include "engine/particles.hpp"
#include "core/rng.hpp"

namespace dem {

struct SimConfig;


// Places cfg.particles_count grains (diameters uniform in [d_min, d_max]) row by row from the base, the top
// row's places chosen at random; returns them at rest. fill.protocol "drop": square boxes of edge d_max + gap,
// each grain at a random point of its box; "dense": a hexagonal lattice of spacing s = d_max + gap (rows of
// per_row and per_row - 1 sites, centred), each grain at a random point within (s - d)/2 of its site.
// Either way no two grains overlap.
ParticleArrays random_fill(const SimConfig& cfg, Rng& rng);

// Moves grain i to a random free spot in the band [y_lo, y_lo + height], |x| <= W/2 - r, at rest.
// Throws InsertionError after max_attempts tries (an insertion is never an overlap).
void reinsert_grain(ParticleArrays& p, std::size_t i, double half_width, double y_lo, double height,
                    int64_t max_attempts, double d_max, Rng& rng);

}  // namespace dem
