// Owns: the damping factor of the linear spring-dashpot, beta(e), written once: the contact law
// (engine/contact_model.hpp) and the collision-time check of the config (config.cpp) both call it.
#pragma once
#include <cmath>
#include <numbers>

namespace dem {

// beta = -ln e / sqrt(pi^2 + ln^2 e): with eta_n = 2 beta sqrt(m_eff k_n) a binary collision has restitution e.
inline double damping_beta(double e) {
  const double le = std::log(e);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}

}  // namespace dem
