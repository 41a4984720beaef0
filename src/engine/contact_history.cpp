// Owns: keeping the shear displacements across list rebuilds (by grain ids), reinsertions and checkpoints.
// Not here: advancing them (the kernels, add_wall_forces), the step order (simulation.cpp).
#include "engine/contact_history.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/cell_list.hpp"

namespace dem {
namespace {

// xi is the displacement of the entry's i relative to its j (v_t = v_i - v_j + ...); keyed, of the lower id's grain
// relative to the other's. Negation is exact, so a pair whose memory order flips keeps its spring bit for bit.
// The rolling displacement flips with it: its vector (along R_eff (omega_i - omega_j) t) is the same from either
// grain, but t = z x n turns over with n, so its coordinate s along t changes sign.
double orientation(int32_t id_i, int32_t id_j) { return id_i < id_j ? 1.0 : -1.0; }

bool by_key(const ShearSpring& a, const ShearSpring& b) { return a.key < b.key; }

const ShearSpring* lookup(const std::vector<ShearSpring>& sorted, uint64_t key) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), ShearSpring{key, 0.0, 0.0}, by_key);
  return it != sorted.end() && it->key == key ? &*it : nullptr;
}

void check_sorted(const std::vector<ShearSpring>& s, const char* what) {
  for (std::size_t k = 1; k < s.size(); ++k)
    if (!(s[k - 1].key < s[k].key)) throw std::invalid_argument(std::string(what) + " springs are not sorted by key");
}

// f(i, k) for every entry k of the list, i its row.
template <class F>
void for_each_entry(const NeighborList& nl, F&& f) {
  for (std::size_t i = 0; i + 1 < nl.offsets.size(); ++i)
    for (std::size_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) f(i, k);
}

}  // namespace

ShearSpring& WallSprings::find(uint64_t key) {
  const ShearSpring* old = lookup(last_, key);
  now_.push_back(old ? *old : ShearSpring{key, 0.0, 0.0});
  return now_.back();
}

void WallSprings::finish_step() {
  std::sort(now_.begin(), now_.end(), by_key);  // keys are unique: one contact per (grain, element) and step
  last_.swap(now_);
  now_.clear();
}

void WallSprings::forget_grain(int32_t id) {
  std::erase_if(last_, [id](const ShearSpring& s) { return wall_key_grain(s.key) == static_cast<uint32_t>(id); });
}

std::vector<ShearSpring> ContactHistory::keyed(const ParticleArrays& p, const NeighborList& nl) const {
  if (!bound_) return keyed_;
  std::vector<ShearSpring> out;
  for_each_entry(nl, [&](std::size_t i, std::size_t k) {
    if (entry_x_[k] == 0.0 && entry_y_[k] == 0.0 && entry_roll_[k] == 0.0) return;
    const int32_t a = p.id[i], b = p.id[nl.neighbors[k]];
    const double sign = orientation(a, b);
    out.push_back({pair_key(a, b), sign * entry_x_[k], sign * entry_y_[k], sign * entry_roll_[k]});
  });
  std::sort(out.begin(), out.end(), by_key);
  return out;
}

void ContactHistory::unbind(const ParticleArrays& p, const NeighborList& nl) {
  if (!bound_) return;
  keyed_ = keyed(p, nl);
  bound_ = false;
}

void ContactHistory::bind(const ParticleArrays& p, const NeighborList& nl) {
  entry_x_.assign(nl.neighbors.size(), 0.0);
  entry_y_.assign(nl.neighbors.size(), 0.0);
  entry_roll_.assign(nl.neighbors.size(), 0.0);
  if (!keyed_.empty())
    for_each_entry(nl, [&](std::size_t i, std::size_t k) {
      const int32_t a = p.id[i], b = p.id[nl.neighbors[k]];
      if (const ShearSpring* s = lookup(keyed_, pair_key(a, b))) {
        entry_x_[k] = orientation(a, b) * s->x;
        entry_y_[k] = orientation(a, b) * s->y;
        entry_roll_[k] = orientation(a, b) * s->roll;
      }
    });
  keyed_.clear();  // a pair the new list lacks is too far apart to touch before the next rebuild
  bound_ = true;
}

void ContactHistory::forget_grain(const ParticleArrays& p, const NeighborList& nl, std::size_t i) {
  const int32_t id = p.id[i];
  walls_.forget_grain(id);
  if (!bound_) {
    std::erase_if(keyed_, [id](const ShearSpring& s) { return pair_key_has(s.key, id); });
    return;
  }
  for_each_entry(nl, [&](std::size_t row, std::size_t k) {
    if (row == i || nl.neighbors[k] == i) entry_x_[k] = entry_y_[k] = entry_roll_[k] = 0.0;
  });
}

ContactHistoryState ContactHistory::state(const ParticleArrays& p, const NeighborList& nl) const {
  return {keyed(p, nl), walls_.springs()};
}

void ContactHistory::restore(ContactHistoryState s, std::size_t n) {
  check_sorted(s.pairs, "pair");
  check_sorted(s.walls, "wall");
  for (const ShearSpring& e : s.pairs) {
    const PairIds ids = pair_ids(e.key);
    if (!(ids.lo < ids.hi && ids.hi < n))
      throw std::invalid_argument("a pair spring names grains outside 0..N-1 or a grain twice");
  }
  for (const ShearSpring& e : s.walls)
    if (wall_key_grain(e.key) >= n) throw std::invalid_argument("a wall spring names a grain outside 0..N-1");
  keyed_ = std::move(s.pairs);
  walls_.set(std::move(s.walls));
  entry_x_.clear();
  entry_y_.clear();
  entry_roll_.clear();
  bound_ = false;
}

}  // namespace dem
