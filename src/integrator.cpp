// Owns: the velocity-Verlet loops (plain SoA loops the compiler vectorises).
// Not here: the step order (simulation.cpp).
#include "integrator.hpp"

namespace dem {

void kick_drift(ParticleArrays& p, double dt) {
  const std::size_t n = p.size();
  const double h = 0.5 * dt;
  double *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data(), *w = p.omega.data();
  const double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  const double *im = p.inv_mass.data(), *ij = p.inv_inertia.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    const double ax = fx[i] * im[i], ay = fy[i] * im[i];
    x[i] += dt * (vx[i] + h * ax);
    y[i] += dt * (vy[i] + h * ay);
    vx[i] += dt * ax;
    vy[i] += dt * ay;
    w[i] += dt * t[i] * ij[i];
  }
}

void kick(ParticleArrays& p, double dt) {
  const std::size_t n = p.size();
  const double h = 0.5 * dt;
  double *vx = p.vx.data(), *vy = p.vy.data(), *w = p.omega.data();
  const double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  const double *fxo = p.fx_old.data(), *fyo = p.fy_old.data(), *to = p.torque_old.data();
  const double *im = p.inv_mass.data(), *ij = p.inv_inertia.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += h * (fx[i] - fxo[i]) * im[i];
    vy[i] += h * (fy[i] - fyo[i]) * im[i];
    w[i] += h * (t[i] - to[i]) * ij[i];
  }
}

void reset_forces(ParticleArrays& p, double gravity) {
  const std::size_t n = p.size();
  double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  double *fxo = p.fx_old.data(), *fyo = p.fy_old.data(), *to = p.torque_old.data();
  const double* m = p.mass.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    fxo[i] = fx[i];
    fyo[i] = fy[i];
    to[i] = t[i];
    fx[i] = 0.0;
    fy[i] = -m[i] * gravity;
    t[i] = 0.0;
  }
}

double kinetic_energy(const ParticleArrays& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double inertia = 1.0 / p.inv_inertia[i];
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * inertia * p.omega[i] * p.omega[i];
  }
  return e;
}

}  // namespace dem
