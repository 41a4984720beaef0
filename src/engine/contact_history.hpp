// Owns: ContactHistory, the shear displacements of the tangential spring (contact.k_t > 0) and the rolling
// displacements of the rolling resistance (contact.rolling = "sds"): one of each per grain-grain contact, kept per neighbour-list entry between rebuilds and by the two grains' ids across them, and one per
// grain-wall contact keyed by (grain id, wall element). Not here: the law (contact_model.hpp), who calls it when.
#pragma once
#include <cstdint>
#include <vector>

#include "core/aligned.hpp"
#include "engine/particles.hpp"

namespace dem {

struct NeighborList;

// One contact's memory: its shear displacement xi [d] and rolling displacement roll [d] (along t = z x n; 0
// without rolling). key: pair_key or wall_key. Lists of them are sorted by key, unique.
struct ShearSpring {
  uint64_t key;
  double x, y;
  double roll = 0.0;
};

// The keys, built and read only here. A pair: the two grain ids, the lower in the high half.
struct PairIds {
  uint32_t lo, hi;  // lo < hi for a valid pair
};
inline uint64_t pair_key(int32_t id_a, int32_t id_b) {  // the pair, whichever grain comes first in memory
  const auto a = static_cast<uint32_t>(id_a), b = static_cast<uint32_t>(id_b);
  return a < b ? (uint64_t{a} << 32) | b : (uint64_t{b} << 32) | a;
}
inline PairIds pair_ids(uint64_t key) { return {static_cast<uint32_t>(key >> 32), static_cast<uint32_t>(key)}; }
inline bool pair_key_has(uint64_t key, int32_t id) {
  const PairIds ids = pair_ids(key);
  return ids.lo == static_cast<uint32_t>(id) || ids.hi == static_cast<uint32_t>(id);
}
// A wall contact: the grain id above the wall element (wall_element in silo_geometry.cpp), which is below 256.
inline constexpr unsigned kWallElementBits = 8;
inline uint64_t wall_key(int32_t id, uint32_t element) {
  return (uint64_t{static_cast<uint32_t>(id)} << kWallElementBits) | element;
}
// All the bits above the element, not truncated to an id: restore's range check sees a corrupt key's.
inline uint64_t wall_key_grain(uint64_t key) { return key >> kWallElementBits; }

// What the checkpoint saves: both lists, sorted by key. The walk lists the fields once for the Writer and the
// Reader of src/run/checkpoint.cpp (value / list as there); ContactHistory::restore checks what it read.
struct ContactHistoryState {
  std::vector<ShearSpring> pairs, walls;
  template <class V>
  void walk(V& v) { walk_fields(v, *this); }  // the Reader's
  template <class V>
  void walk(V& v) const { walk_fields(v, *this); }  // the Writer's

 private:
  template <class V, class S>
  static void walk_fields(V& v, S& s) {
    auto spring = [&v](auto& e) {
      v.value("shear spring key", e.key);
      v.value("shear spring x", e.x);
      v.value("shear spring y", e.y);
      v.value("rolling displacement", e.roll);
    };
    v.list("pair spring", s.pairs, sizeof(ShearSpring), spring);
    v.list("wall spring", s.walls, sizeof(ShearSpring), spring);
  }
};

// The wall springs of one step: find() returns the spring a contact had last step (0, 0 if none) and keeps it
// for the next; what no contact found this step (its contact opened) is gone after finish_step().
class WallSprings {
 public:
  ShearSpring& find(uint64_t key);
  void finish_step();  // the springs found this step, sorted, become the ones the next step finds
  void forget_grain(int32_t id);
  const std::vector<ShearSpring>& springs() const { return last_; }
  void set(std::vector<ShearSpring> s) { last_ = std::move(s); }

 private:
  std::vector<ShearSpring> last_;  // sorted by key
  std::vector<ShearSpring> now_;   // in the order of this step's contacts
};

class ContactHistory {
 public:
  // Shear displacement of each entry of the list last bound (zero for a pair not in contact): the kernels read
  // and advance them in place, and zero an entry whose pair does not touch.
  double* pair_x() { return entry_x_.data(); }
  double* pair_y() { return entry_y_.data(); }
  double* pair_roll() { return entry_roll_.data(); }  // rolling displacement of each entry, as pair_x
  WallSprings& walls() { return walls_; }

  // Around a rebuild that permutes p and replaces nl: unbind keys the entries by grain ids (before), bind gives
  // each entry of the new list its pair's displacement (after). unbind without a bound list does nothing.
  void unbind(const ParticleArrays& p, const NeighborList& nl);
  void bind(const ParticleArrays& p, const NeighborList& nl);
  // A reinserted grain (memory index i) starts without springs.
  void forget_grain(const ParticleArrays& p, const NeighborList& nl, std::size_t i);

  ContactHistoryState state(const ParticleArrays& p, const NeighborList& nl) const;
  // Replaces the history with a saved one (unbound: the next rebuild binds it). Throws std::invalid_argument
  // when a list is unsorted or names a grain id outside [0, n) or a pair of a grain with itself.
  void restore(ContactHistoryState s, std::size_t n);

 private:
  std::vector<ShearSpring> keyed(const ParticleArrays& p, const NeighborList& nl) const;  // entries with memory

  AlignedVector<double> entry_x_, entry_y_, entry_roll_;
  bool bound_ = false;
  std::vector<ShearSpring> keyed_;  // the pair springs while unbound
  WallSprings walls_;
};

}  // namespace dem
