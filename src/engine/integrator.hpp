// Owns: velocity-Verlet time stepping of translation and rotation, with the velocities the forces see
// predicted to the end of the step, and the force reset with gravity. Not here: forces.
//
// Velocity Verlet: x(t+dt) = x + dt v + dt^2/2 a(t);  v(t+dt) = v + dt/2 (a(t) + a(t+dt)).
// The dashpot needs v(t+dt) before a(t+dt) is known. Evaluating it at the half step v + dt/2 a(t) (as
// LAMMPS does) lags the damping by dt/2 and raises the binary restitution from 0.9 to ~0.908 at
// dt = t_c/20; the predictor v + dt a(t) is second-order and keeps it within 1e-3 of e. Positions and
// final velocities are exactly velocity Verlet's.
#pragma once
#include "engine/particles.hpp"

namespace dem {

// v += dt/2 (a_new - a_old): turns the prediction into velocity Verlet's v(t+dt).
// threads (here and below): OpenMP threads the pass may use (small N uses fewer).
void kick(ParticleArrays& p, double dt, int threads);
// Moves F, T into F_old, T_old; then F = (0, -m g), T = 0.
void reset_forces(ParticleArrays& p, double gravity);
// What the step needs to know after the drift, found in the same pass.
struct DriftScan {
  double y_min;     // lowest centre [d]: no grain has left while y_min >= -exit_depth
  double disp_sq;   // largest NeighborList::moved_sq since (xb, yb) [d^2]; +inf when xb is null
};
// The kick-drift x += dt (v + dt/2 a), v += dt a (the predicted end-of-step velocity the forces see),
// then reset_forces, fused into one pass over the arrays, plus the scan above. xb, yb: positions at the last list build (or null). OpenMP over grains.
DriftScan kick_drift_reset(ParticleArrays& p, double dt, double gravity, const double* xb, const double* yb,
                           int threads);
// Sum of translational and rotational kinetic energy [rho g d^3].
double kinetic_energy(const ParticleArrays& p);

}  // namespace dem
