// Owns: the fast tier's SIMD force pass, written once over the wide operations (W) of an ISA file: the force law
// of contact_model.hpp rearranged for speed (FMA, one division per normal and one per tangential force).
// Not here: the reference tier's pass (simd_force_pass.hpp, bitwise the scalar kernel), intrinsics, blocks.
//
// Same model as contact_force(), other rounding: the operation order below is not the reference's, so each
// contact's force agrees with it to a few ulp (tests/kernels/test_fast_tier.cpp states and checks the bound).
// Rearrangements, each exact in real arithmetic:
//  - n = (dx, dy) / |x_i - x_j| by one reciprocal and two products (the reference divides twice);
//  - F_t = -min(eta_t |v_t|, mu |F_n|) v_t / |v_t| = -min(eta_t, mu |F_n| / |v_t|) v_t: one division, and none
//    where v_t = 0 (there F_t = 0, as in the reference);
//  - a*b + c written as fused multiply-adds (one rounding instead of two).
// The radii come from the distance pass (ContactBlock::ri, rj: PairStages::carry_radii), the i-side fields through
// W::gather_rows (rows are sorted within a block: an ISA may read them as a window instead of a gather).
// Deterministic: the same instructions in the same order for a given input, whatever the thread count.
#pragma once
#include <cstdint>

#include "kernels/pair_pipeline.hpp"

namespace dem::kernels {
namespace {

// W adds to simd_force_pass.hpp's operations: fmadd(a, b, c) = a b + c and fnmadd(a, b, c) = c - a b (one
// rounding each), min(a, b) (both finite here), gather_rows(base, idx, n): base[idx[l]] for a sorted idx; on masks,
// and_(a, b), all_lanes(), all_of(counted, m): m holds in every lane of counted.
// The force of W::kLanes contacts: the fast law, written once for the block pass below and a fused stage
// (avx512.cpp's). ri, rj, wi, wj: radii and spins; vrx, vry: v_i - v_j; rsq, dx, dy as the distance pass made them;
// counted: the lanes whose results are used (the others may take the slower branch's values or not).
constexpr double kStickMargin = 1e-9;  // [1] relative margin of the sticking test in fast_force

template <class W>
struct FastForceConstants {
  typename W::V k_n, mu, eta_t_ratio, zero, one, stick_margin;
  typename W::V k_t, inv_k_t;  // the tangential spring (contact.k_t; 0 for the viscous law, which reads neither)
  explicit FastForceConstants(const ContactParams& cp)
      : k_n(W::set1(cp.k_n)), mu(W::set1(cp.mu_p)), eta_t_ratio(W::set1(cp.eta_t_ratio)), zero(W::set1(0.0)),
        one(W::set1(1.0)), stick_margin(W::set1(1.0 + kStickMargin)), k_t(W::set1(cp.k_t)),
        inv_k_t(W::set1(cp.k_t > 0.0 ? 1.0 / cp.k_t : 0.0)) {}
};
template <class W>
struct FastForce {
  typename W::V fx, fy, ti, tj;  // force on i from j; ti = -r_i (n x F_t)_z, tj = -r_j (n x F_t)_z
};
// What both laws share: the normal, the normal force, the tangential slip velocity, eta_t and the Coulomb cap.
template <class W>
struct FastNormalPart {
  typename W::V nx, ny, f_n, vtx, vty, eta_t, cap;
};

template <class W>
FastNormalPart<W> fast_normal_part(const FastForceConstants<W>& k, bool clip_normal, typename W::V ri,
                                   typename W::V rj, typename W::V wi, typename W::V wj, typename W::V vrx,
                                   typename W::V vry, typename W::V rsq, typename W::V dx, typename W::V dy,
                                   typename W::V eta_n) {
  using V = typename W::V;
  const V dist = W::sqrt(rsq);
  const V inv_dist = W::div(k.one, dist);
  const V nx = W::mul(dx, inv_dist), ny = W::mul(dy, inv_dist);
  const V delta = W::sub(W::add(ri, rj), dist);
  const V w_sum = W::fmadd(wi, ri, W::mul(wj, rj));
  // contact-point relative velocity, its normal and tangential parts
  const V ux = W::fmadd(w_sum, ny, vrx);
  const V uy = W::fnmadd(w_sum, nx, vry);
  const V vn = W::fmadd(ux, nx, W::mul(uy, ny));
  V f_n = W::fnmadd(eta_n, vn, W::mul(k.k_n, delta));
  if (clip_normal) f_n = W::select(W::lt(f_n, k.zero), k.zero, f_n);
  return {nx, ny, f_n, W::fnmadd(vn, nx, ux), W::fnmadd(vn, ny, uy), W::mul(k.eta_t_ratio, eta_n),
          W::mul(k.mu, W::abs(f_n))};
}

// The total force and the two torques from the normal part and F_t.
template <class W>
FastForce<W> fast_assemble(const FastNormalPart<W>& c, typename W::V ri, typename W::V rj, typename W::V ftx,
                           typename W::V fty) {
  const typename W::V t_cross = W::fnmadd(c.ny, ftx, W::mul(c.nx, fty));
  return {W::fmadd(c.f_n, c.nx, ftx), W::fmadd(c.f_n, c.ny, fty), W::neg(W::mul(ri, t_cross)),
          W::neg(W::mul(rj, t_cross))};
}

template <class W>
FastForce<W> fast_force(const FastForceConstants<W>& k, bool clip_normal, typename W::V ri, typename W::V rj,
                        typename W::V wi, typename W::V wj, typename W::V vrx, typename W::V vry, typename W::V rsq,
                        typename W::V dx, typename W::V dy, typename W::V eta_n, typename W::M counted) {
  using V = typename W::V;
  const FastNormalPart<W> c = fast_normal_part<W>(k, clip_normal, ri, rj, wi, wj, vrx, vry, rsq, dx, dy, eta_n);
  const V vt_sq = W::fmadd(c.vtx, c.vtx, W::mul(c.vty, c.vty));
  // F_t / |v_t| = min(eta_t, mu |F_n| / |v_t|), zero where v_t = 0. Where every counted lane sticks, clearly
  // (cap^2 > (1 + kStickMargin) eta_t^2 v_t^2 > 0), the min is eta_t: no square root or division needed, and the
  // same bits (a few roundings move each side by < 1e-15 relative; the margin is 1e-9, so the rounded quotient
  // below would exceed eta_t too). The divider is what the pass waits on (docs/PERFORMANCE.md, 2026-12-24).
  const typename W::M sticks =
      W::gt(W::mul(c.cap, c.cap), W::mul(W::mul(k.stick_margin, W::mul(c.eta_t, c.eta_t)), vt_sq));
  V ft_per_vt = c.eta_t;
  if (!W::all_of(counted, W::and_(sticks, W::gt(vt_sq, k.zero)))) {
    const V vt = W::sqrt(vt_sq);
    ft_per_vt = W::min(W::div_or_zero(W::gt(vt, k.zero), c.cap, vt), c.eta_t);
  }
  return fast_assemble<W>(c, ri, rj, W::neg(W::mul(ft_per_vt, c.vtx)), W::neg(W::mul(ft_per_vt, c.vty)));
}

// The spring law (contact_force_history) of W::kLanes contacts: xi_x, xi_y the shear displacements before the
// step, returned advanced (sx, sy). Where no counted lane slides (|F_t|^2 < cap^2) no square root or division.
template <class W>
struct FastSpringForce {
  FastForce<W> f;
  typename W::V sx, sy;
};
template <class W>
FastSpringForce<W> fast_force_spring(const FastForceConstants<W>& k, bool clip_normal, typename W::V ri,
                                     typename W::V rj, typename W::V wi, typename W::V wj, typename W::V vrx,
                                     typename W::V vry, typename W::V rsq, typename W::V dx, typename W::V dy,
                                     typename W::V eta_n, typename W::V dt, typename W::V xi_x, typename W::V xi_y,
                                     typename W::M counted) {
  using V = typename W::V;
  const FastNormalPart<W> c = fast_normal_part<W>(k, clip_normal, ri, rj, wi, wj, vrx, vry, rsq, dx, dy, eta_n);
  // advance by v_t dt, then back onto the tangent plane (the pair has turned)
  V sx = W::fmadd(c.vtx, dt, xi_x), sy = W::fmadd(c.vty, dt, xi_y);
  const V sn = W::fmadd(sx, c.nx, W::mul(sy, c.ny));
  sx = W::fnmadd(sn, c.nx, sx);
  sy = W::fnmadd(sn, c.ny, sy);
  V ftx = W::neg(W::fmadd(k.k_t, sx, W::mul(c.eta_t, c.vtx)));
  V fty = W::neg(W::fmadd(k.k_t, sy, W::mul(c.eta_t, c.vty)));
  const V ft_sq = W::fmadd(ftx, ftx, W::mul(fty, fty)), cap_sq = W::mul(c.cap, c.cap);
  if (!W::all_of(counted, W::lt(ft_sq, cap_sq))) {  // sliding: the force on the cone, the spring just so long
    const typename W::M slides = W::gt(ft_sq, cap_sq);
    const V scale = W::div_or_zero(slides, c.cap, W::sqrt(ft_sq));
    ftx = W::select(slides, W::mul(scale, ftx), ftx);
    fty = W::select(slides, W::mul(scale, fty), fty);
    sx = W::select(slides, W::neg(W::mul(W::fmadd(c.eta_t, c.vtx, ftx), k.inv_k_t)), sx);
    sy = W::select(slides, W::neg(W::mul(W::fmadd(c.eta_t, c.vty, fty), k.inv_k_t)), sy);
  }
  return {fast_assemble<W>(c, ri, rj, ftx, fty), sx, sy};
}

// kSpring: the spring law with each contact's shear displacement read and written back at its list entry ck
// (per lane, after the vector math: only the nc real contacts, the padding's ck is 0).
template <class W, bool kSpring = false>
void fast_contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  using V = typename W::V;
  constexpr uint32_t L = W::kLanes;
  const FastForceConstants<W> k(cp);
  const V dt = W::set1(in.dt);
  for (uint32_t c = 0; c < nc; c += L) {
    const uint32_t *vi = b.ci + c, *vj = b.cj + c;
    const V vrx = W::sub(W::gather_rows(in.vx, vi, in.n), W::gather(in.vx, vj));
    const V vry = W::sub(W::gather_rows(in.vy, vi, in.n), W::gather(in.vy, vj));
    const V ri = W::load(b.ri + c), rj = W::load(b.rj + c);
    const V wi = W::gather_rows(in.omega, vi, in.n), wj = W::gather(in.omega, vj);
    // eta_n: normal_damping() of the pair, kept per list entry
    const V eta_n = W::gather(in.eta_n, b.ck + c);
    FastForce<W> f;
    if constexpr (kSpring) {
      const FastSpringForce<W> s =
          fast_force_spring<W>(k, cp.clip_normal, ri, rj, wi, wj, vrx, vry, W::load(b.rsq + c), W::load(b.dx + c),
                               W::load(b.dy + c), eta_n, dt, W::gather(in.shear_x, b.ck + c),
                               W::gather(in.shear_y, b.ck + c), W::all_lanes());
      f = s.f;
      alignas(64) double sx[L], sy[L];
      W::store(sx, s.sx);
      W::store(sy, s.sy);
      for (uint32_t l = 0; l < L && c + l < nc; ++l) {
        in.shear_x[b.ck[c + l]] = sx[l];
        in.shear_y[b.ck[c + l]] = sy[l];
      }
    } else {
      f = fast_force<W>(k, cp.clip_normal, ri, rj, wi, wj, vrx, vry, W::load(b.rsq + c), W::load(b.dx + c),
                        W::load(b.dy + c), eta_n, W::all_lanes());
    }
    W::store(b.fx + c, f.fx);
    W::store(b.fy + c, f.fy);
    W::store(b.ti + c, f.ti);
    W::store(b.tj + c, f.tj);
  }
}

}  // namespace
}  // namespace dem::kernels
