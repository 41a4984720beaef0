// Owns: ContactLaw, the run's contact law (chosen once, from ContactParams), and the two views of the law's state
// per contact that the kernels (PairState) and the wall contacts (WallState) receive. Not here: the laws'
// arithmetic (contact_model.hpp), keeping the state across rebuilds and checkpoints (contact_state.hpp).
#pragma once
#include <cstddef>
#include <string_view>

#include "engine/contact_model.hpp"

namespace dem {

// A new law is a new value here (before the count), one line in contact_law(), its names, and a case wherever
// a switch over ContactLaw does not compile without it (docs/HACKING.md, "How to add a contact law").
enum class ContactLaw : unsigned char {
  kViscous,  // contact_force: tangential force from the slip velocity alone, no memory
  kSpring,   // contact_force_history: a tangential spring with a shear displacement per contact (contact.k_t > 0)
  // Rolling resistance (contact.rolling = "sds", rolling_resistance) on top of either tangential law, with a
  // rolling displacement per contact: a part that combines with the others is one value per combination.
  kViscousRolling,  // contact_force + rolling_resistance
  kSpringRolling,   // contact_force_history + rolling_resistance
};
inline constexpr std::size_t kContactLawCount = 4;

// The one place the parameters decide the law; the Simulation calls it once.
inline ContactLaw contact_law(const ContactParams& cp) {
  if (cp.rolling) return cp.k_t > 0.0 ? ContactLaw::kSpringRolling : ContactLaw::kViscousRolling;
  return cp.k_t > 0.0 ? ContactLaw::kSpring : ContactLaw::kViscous;
}

// The parts of a law, for the kernels' `if constexpr` branches: the tangential spring and the rolling spring.
constexpr bool has_shear_spring(ContactLaw law) { return law == ContactLaw::kSpring || law == ContactLaw::kSpringRolling; }
constexpr bool has_rolling(ContactLaw law) {
  return law == ContactLaw::kViscousRolling || law == ContactLaw::kSpringRolling;
}

// True for a law that remembers something per contact (handed over at rebuilds, in the checkpoint).
constexpr bool has_contact_state(ContactLaw law) { return has_shear_spring(law) || has_rolling(law); }

// For messages: what a kernel without the law lacks, and the keys that choose the law.
struct ContactLawNames {
  std::string_view kernel_part;  // "kernel 'avx2' has no <kernel_part>"
  std::string_view chosen_by;    // "..., which <chosen_by> needs"
};
constexpr ContactLawNames contact_law_names(ContactLaw law) {
  switch (law) {
    case ContactLaw::kViscous: return {"viscous contact law", "contact.k_t = 0"};
    case ContactLaw::kSpring: return {"contact history", "contact.k_t > 0"};
    case ContactLaw::kViscousRolling: return {"rolling resistance", "contact.rolling = \"sds\" with contact.k_t = 0"};
    case ContactLaw::kSpringRolling:
      return {"rolling resistance with contact history", "contact.rolling = \"sds\" with contact.k_t > 0"};
  }
  return {"contact law", "the config"};
}

// The law's state per entry of the neighbour list, as a kernel receives it (null pointers for a law without
// state). The kernel reads and advances a touching entry's state in place and zeroes a parted entry's.
struct PairState {
  double* shear_x = nullptr;  // kSpring: shear displacement xi of each list entry [d]
  double* shear_y = nullptr;
  double dt = 0.0;  // the step the state advances by; 0 for a force evaluation that is no step (initial forces)
  double* roll = nullptr;  // has_rolling: rolling displacement s of each entry along t = z x n [d] (docs/MODEL.md)
};

class WallSprings;
// The law's state of the grain-wall contacts, as add_wall_forces receives it (springs null without state).
struct WallState {
  ContactLaw law = ContactLaw::kViscous;
  WallSprings* springs = nullptr;  // with state: one shear and rolling displacement per (grain id, wall element)
  double dt = 0.0;                 // as PairState::dt
};

}  // namespace dem
