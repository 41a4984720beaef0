// Owns: ContactState, the run's contact law with its state per contact, as the step uses it: the one object
// that knows whether the law keeps state (the rebuild, reinsertion, force and checkpoint calls go through it
// and are no-ops for a law without). Not here: the bookkeeping itself (contact_history.hpp), the laws.
#pragma once
#include <cstddef>
#include <utility>

#include "engine/contact_history.hpp"
#include "engine/contact_law.hpp"

namespace dem {

class ContactState {
 public:
  explicit ContactState(ContactLaw law) : law_(law) {}
  ContactLaw law() const { return law_; }

  // Around a rebuild that permutes p and replaces nl (ContactHistory::unbind / bind).
  void unbind(const ParticleArrays& p, const NeighborList& nl) {
    if (kept()) history_.unbind(p, nl);
  }
  void bind(const ParticleArrays& p, const NeighborList& nl) {
    if (kept()) history_.bind(p, nl);
  }
  // A reinserted grain (memory index i) starts without state.
  void forget_grain(const ParticleArrays& p, const NeighborList& nl, std::size_t i) {
    if (kept()) history_.forget_grain(p, nl, i);
  }
  // The views of one force evaluation that advances the state by dt.
  PairState pairs(double dt) {
    return kept() ? PairState{history_.pair_x(), history_.pair_y(), dt, history_.pair_roll()} : PairState{};
  }
  WallState walls(double dt) { return kept() ? WallState{law_, &history_.walls(), dt} : WallState{law_}; }

  // Keyed by grain ids (empty lists for a law without state), and putting saved ones back (ContactHistory).
  ContactHistoryState saved(const ParticleArrays& p, const NeighborList& nl) const { return history_.state(p, nl); }
  void restore(ContactHistoryState s, std::size_t n) { history_.restore(std::move(s), n); }

 private:
  bool kept() const { return has_contact_state(law_); }

  ContactLaw law_;
  ContactHistory history_;  // used only when the law keeps state
};

}  // namespace dem
