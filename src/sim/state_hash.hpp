// Owns: state_hash, a 64-bit FNV-1a hash of the particle state in id order (independent of the cell sort),
// so two runs can be checked for bitwise equality from summary.json. Not here: checkpoints.
#pragma once
#include <cstdint>
#include <string>
#include "engine/particles.hpp"

namespace dem {
uint64_t state_hash(const ParticleArrays& p);
std::string hash_hex(uint64_t h);
}  // namespace dem
