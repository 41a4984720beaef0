// Owns: the hash over x, y, vx, vy, omega of every grain, visited in id order.
// Not here: anything that reads the hash (tests, run_driver).
#include "sim/state_hash.hpp"

#include <cstdio>
#include <cstring>
#include <vector>

#include "core/fnv1a.hpp"

namespace dem {

uint64_t state_hash(const ParticleArrays& p) {
  std::vector<uint32_t> by_id(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) by_id[static_cast<std::size_t>(p.id[k])] = static_cast<uint32_t>(k);
  uint64_t h = kFnv1aOffsetBasis;
  auto mix = [&h](double v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    h = fnv1a64(std::string_view(b, sizeof b), h);
  };
  for (uint32_t k : by_id) {
    mix(p.x[k]); mix(p.y[k]); mix(p.vx[k]); mix(p.vy[k]); mix(p.omega[k]);
  }
  return h;
}

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace dem
