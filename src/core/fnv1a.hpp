// Owns: FNV-1a-64, the one hash of the project: the checkpoint checksum, config_hash and state_hash.
// Not here: what is hashed (checkpoint.cpp, state_hash.cpp).
#pragma once
#include <cstdint>
#include <string_view>

namespace dem {

constexpr uint64_t kFnv1aOffsetBasis = 0xcbf29ce484222325ull;  // FNV-1a-64 parameters (Fowler, Noll, Vo)
constexpr uint64_t kFnv1aPrime = 0x100000001b3ull;

// Hash of `bytes`, continuing from h (pass a previous result to hash a sequence of pieces).
inline uint64_t fnv1a64(std::string_view bytes, uint64_t h = kFnv1aOffsetBasis) {
  for (unsigned char c : bytes) h = (h ^ c) * kFnv1aPrime;
  return h;
}

}  // namespace dem
