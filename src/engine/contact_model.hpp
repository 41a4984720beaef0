// Owns: ContactParams and the force law of docs/MODEL.md as pure inline functions, written once and
// called by the scalar reference kernel and the wall contacts. Not here: loops over contacts (kernels/).
//
// Contact with overlap delta > 0, unit normal n (from j to i), radii r_i, r_j:
//   v_rel = (v_i - v_j) + (omega_i r_i + omega_j r_j) (n x z),  n x z = (n_y, -n_x)
//   F_n   = k_n delta - eta_n (v_rel . n)                       along n (force on i)
//   eta_n = 2 beta sqrt(m_eff k_n),  beta = -ln e / sqrt(pi^2 + ln^2 e)   (restitution exactly e)
//   F_t   = -min(eta_t |v_t|, mu |F_n|) v_t/|v_t|,  eta_t = eta_t_ratio * eta_n,  v_t = v_rel - (v_rel.n) n
//   torque on i = -r_i (n x F_t)_z, on j = -r_j (n x F_t)_z (both oppose the slip)
// A wall is a j with infinite mass, zero velocity and zero radius: m_eff = m_i.
//
// With a tangential spring k_t > 0 (contact_force_history, LAMMPS's gran/hooke/history) the tangential force
// has a memory, the shear displacement xi of the contact (kept in the tangent plane):
//   xi <- xi + v_t dt, then xi <- xi - (xi.n) n          (advance, then follow the pair's rotation)
//   F_t = -(k_t xi + eta_t v_t); where |F_t| > mu |F_n|: F_t <- F_t mu |F_n| / |F_t|, xi <- -(F_t + eta_t v_t) / k_t
// (the rescaling is LAMMPS's xi <- (cap/|F_t|)(xi + eta_t v_t / k_t) - eta_t v_t / k_t, written for the capped force).
//
// Rolling resistance (contact.rolling = "sds", rolling_resistance; LAMMPS pair granular's `rolling sds`), on top
// of either law, for disks in the x-y plane (derivation in docs/MODEL.md, "Rolling resistance"). With
// R_eff = r_i r_j / (r_i + r_j) (a wall: R_eff = r_i) and t = z x n = (-n_y, n_x), the rolling velocity is
// R_eff (omega_i - omega_j) t and the rolling displacement s t, kept as the scalar s along t:
//   s <- s + R_eff (omega_i - omega_j) dt
//   F_r = -(k_r s + gamma_r R_eff (omega_i - omega_j)); where |F_r| > mu_r |F_n|: F_r <- mu_r |F_n| sign F_r,
//   s <- -(F_r + gamma_r R_eff (omega_i - omega_j)) / k_r (as the tangential spring's rescaling)
//   torque on i += R_eff F_r, on j -= R_eff F_r (opposes the relative rolling; cap mu_r |F_n| R_eff)
#pragma once
#include <cmath>
#include <numbers>

#include "core/damping.hpp"

namespace dem {

struct ContactParams {
  double k_n;          // normal stiffness [rho g d]
  double beta_p;       // -ln e_p / sqrt(pi^2 + ln^2 e_p), grain-grain
  double beta_w;       // same for e_w, grain-wall
  double mu_p, mu_w;   // Coulomb friction coefficients
  double eta_t_ratio;  // eta_t / eta_n
  bool clip_normal;    // F_n = max(F_n, 0) when set
  double k_t = 0.0;    // tangential spring [rho g d]; 0: the viscous law above (contact_force), > 0: contact_force_history
  bool rolling = false;  // rolling resistance (rolling_resistance) on top of the law k_t chooses
  double k_r = 0.0;      // rolling spring [rho g d]
  double gamma_r = 0.0;  // rolling damping [rho d^2 sqrt(g/d)]
  double mu_r = 0.0;     // rolling friction: |F_r| <= mu_r |F_n|, the torque at most mu_r |F_n| R_eff
};


// Force on i (fx, fy) and the torque factor: the caller adds torque_i = -r_i * t_cross, torque_j = -r_j * t_cross.
struct ContactForce {
  double fx, fy;    // total force on i [rho g d^2]
  double t_cross;   // (n x F_t)_z
  double f_n;       // signed normal force magnitude (for the collisional stress and guards)
};

// Reduced mass m_i m_j / (m_i + m_j) of a grain pair, and the normal damping coefficient 2 beta sqrt(m_eff k_n)
// for it: written once, here, for the force law below and for kernels that keep it per pair of their list.
inline double reduced_mass(double m_i, double m_j) { return m_i * m_j / (m_i + m_j); }
inline double normal_damping(double m_eff, double beta, const ContactParams& p) {
  return 2.0 * beta * std::sqrt(m_eff * p.k_n);
}

// What both laws below share: the contact point's relative velocity split along the normal, the normal damping, and
// the normal force (spring-dashpot, clipped at 0 where contact.clip_normal asks). Always inlined, so each law
// compiles to the instructions it had with these lines written out (callgrind counted a plain inline helper 0.85 %
// more instructions in compact's k_t = 0 loop: a784949).
struct NormalPart {
  double vtx, vty;  // tangential relative velocity of the contact point
  double eta_n;     // normal damping coefficient of this pair
  double f_n;       // signed normal force magnitude
};
[[gnu::always_inline]] inline NormalPart normal_part(double delta, double nx, double ny, double vrx, double vry,
                                                     double w_sum, double m_eff, double beta, const ContactParams& p) {
  // contact-point relative velocity
  const double ux = vrx + w_sum * ny;
  const double uy = vry - w_sum * nx;
  const double vn = ux * nx + uy * ny;
  const double eta_n = normal_damping(m_eff, beta, p);
  double f_n = p.k_n * delta - eta_n * vn;
  if (p.clip_normal && f_n < 0.0) f_n = 0.0;
  return {ux - vn * nx, uy - vn * ny, eta_n, f_n};
}

// The whole force law for one contact. nx, ny: unit normal from j to i. vrx, vry: v_i - v_j.
// w_sum = omega_i r_i + omega_j r_j. m_eff: reduced mass. beta, mu: per contact kind.
inline ContactForce contact_force(double delta, double nx, double ny, double vrx, double vry, double w_sum,
                                  double m_eff, double beta, double mu, const ContactParams& p) {
  const NormalPart c = normal_part(delta, nx, ny, vrx, vry, w_sum, m_eff, beta, p);
  const double vt = std::sqrt(c.vtx * c.vtx + c.vty * c.vty);
  double ftx = 0.0, fty = 0.0;
  if (vt > 0.0) {
    const double ft = std::min(p.eta_t_ratio * c.eta_n * vt, mu * std::fabs(c.f_n));
    ftx = -ft * c.vtx / vt;
    fty = -ft * c.vty / vt;
  }
  return {c.f_n * nx + ftx, c.f_n * ny + fty, nx * fty - ny * ftx, c.f_n};
}

// The law with the tangential spring (k_t > 0; the header's second law). Arguments as contact_force; xi_x, xi_y:
// this contact's shear displacement, advanced by dt and rescaled in place (0, 0 for a contact that just formed).
inline ContactForce contact_force_history(double delta, double nx, double ny, double vrx, double vry, double w_sum,
                                          double m_eff, double beta, double mu, const ContactParams& p, double dt,
                                          double& xi_x, double& xi_y) {
  const NormalPart c = normal_part(delta, nx, ny, vrx, vry, w_sum, m_eff, beta, p);
  double sx = xi_x + c.vtx * dt;
  double sy = xi_y + c.vty * dt;
  const double sn = sx * nx + sy * ny;
  sx -= sn * nx;
  sy -= sn * ny;
  const double eta_t = p.eta_t_ratio * c.eta_n;
  double ftx = -(p.k_t * sx + eta_t * c.vtx);
  double fty = -(p.k_t * sy + eta_t * c.vty);
  const double ft = std::sqrt(ftx * ftx + fty * fty);
  const double cap = mu * std::fabs(c.f_n);
  if (ft > cap) {  // sliding: the force on the cone, the spring stretched just so far
    const double scale = cap / ft;
    ftx *= scale;
    fty *= scale;
    sx = -(ftx + eta_t * c.vtx) / p.k_t;
    sy = -(fty + eta_t * c.vty) / p.k_t;
  }
  xi_x = sx;
  xi_y = sy;
  return {c.f_n * nx + ftx, c.f_n * ny + fty, nx * fty - ny * ftx, c.f_n};
}

// The rolling resistance of one contact (the header's third part): returns the torque on i, R_eff F_r (j gets
// its negative; a wall none). w_rel = omega_i - omega_j; f_n: the contact's signed normal force (ContactForce).
// s: this contact's rolling displacement along t, advanced by dt and rescaled in place (0 for a new contact).
inline double rolling_resistance(double r_eff, double w_rel, double f_n, const ContactParams& p, double dt,
                                 double& s) {
  const double v_roll = r_eff * w_rel;
  double roll = s + v_roll * dt;
  double f_r = -(p.k_r * roll + p.gamma_r * v_roll);
  const double cap = p.mu_r * std::fabs(f_n);
  if (std::fabs(f_r) > cap) {  // slipping in rotation: the torque at its cap, the spring stretched just so far
    f_r = std::copysign(cap, f_r);
    roll = -(f_r + p.gamma_r * v_roll) / p.k_r;
  }
  s = roll;
  return r_eff * f_r;
}

// R_eff of a grain pair (LAMMPS's Reff), the lever of the rolling torque.
inline double rolling_radius(double r_i, double r_j) { return r_i * r_j / (r_i + r_j); }

}  // namespace dem
