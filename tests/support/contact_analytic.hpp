// Owns: the closed-form solution of one linear spring-dashpot contact (the law of contact_model.hpp) for the
// analytic contact tests: duration, rebound speed, normal impulse and the integral of |F_n|, with and
// without clip_normal. Not here: anything computed by the engine (the tests compare it with this).
#pragma once
#include <cmath>
#include <numbers>

namespace dem::test {

// Normal motion of a contact of reduced mass m, stiffness k, damping beta, approached at speed v > 0:
//   m delta'' = -F_n,  F_n = k delta + eta delta',  eta = 2 beta sqrt(m k),  delta(0) = 0, delta'(0) = v
//   delta(t) = (v / w) e^{-g t} sin(w t),  g = eta / (2 m),  w = sqrt(k/m - g^2)
// Without clipping the contact ends at t_c = pi / w with rebound speed e v. F_n changes sign at t* before
// that (the dashpot pulls); with clip_normal the force is 0 from t* on, the grains separate freely at the
// speed they had at t*, and the overlap closes after another delta(t*) / v(t*).
struct NormalContact {
  double m, k, beta, v;
  bool clip;
  double eta() const { return 2.0 * beta * std::sqrt(m * k); }
  double g() const { return eta() / (2.0 * m); }
  double w() const { return std::sqrt(k / m - g() * g()); }
  double delta(double t) const { return v / w() * std::exp(-g() * t) * std::sin(w() * t); }
  double rate(double t) const {  // delta'(t)
    return v * std::exp(-g() * t) * (std::cos(w() * t) - g() / w() * std::sin(w() * t));
  }
  double force(double t) const { return k * delta(t) + eta() * rate(t); }
  // t*: F_n = 0 inside (0, pi/w). F_n(t) ~ e^{-gt} [(k/w - eta g/w) sin wt + eta cos wt] has one root there.
  double t_star() const {
    double lo = 0.5 * std::numbers::pi / w(), hi = std::numbers::pi / w();  // F_n > 0 at the deepest point
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (force(mid) > 0.0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  double duration() const {
    if (!clip) return std::numbers::pi / w();
    const double ts = t_star();
    return ts + delta(ts) / -rate(ts);
  }
  double rebound_speed() const { return clip ? -rate(t_star()) : -rate(std::numbers::pi / w()); }
  // Time during which F_n > 0 (the tangential force can act: its cap is mu |F_n|, and 0 once clipped).
  double pushing_time() const { return t_star(); }
  // The integral of |F_n| over the contact (the Coulomb-capped tangential impulse is mu times it).
  // F_n >= 0 until t*, then (unclipped) <= 0: |J| = m (v + v*) + m (v* - v_out) with v* = -delta'(t*).
  double abs_normal_impulse() const {
    const double vs = -rate(t_star());
    if (clip) return m * (v + vs);
    return m * (v + vs) + m * (vs - rebound_speed());
  }
  // Time with nonzero F_n (the viscous tangential force acts while mu |F_n| exceeds it).
  double force_time() const { return clip ? t_star() : std::numbers::pi / w(); }
};

}  // namespace dem::test
