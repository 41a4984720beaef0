// Owns: the SIMD force pass, written once over a small set of wide operations (W): the normals, then the force law
// of contact_model.hpp for W::kLanes contacts at a time. Each ISA file supplies its W and instantiates it.
// Not here: intrinsics (avx2.cpp, avx512.cpp define W), the distance pass, blocks and accumulation (pair_pipeline.cpp).
//
// W provides, on V (kLanes doubles) and M (a lane mask):
//   load(p), store(p, v), set1(a), gather(base, idx)   (idx: kLanes 32-bit indices in memory)
//   add, sub, mul, div, sqrt, neg (flips the sign), abs
//   lt(a, b), gt(a, b) -> M;  select(m, a, b): a where m, else b;  div_or_zero(m, a, b): a / b where m, else +0
// Every operation rounds as its scalar counterpart, and the order below is contact_force()'s, with FMA
// contraction off in the including file: each contact's force is bitwise the reference's.
// Included only by ISA files, after their W: everything here has internal linkage (an anonymous namespace),
// so the copies built with different ISA flags never merge.
#pragma once
#include <cstdint>

#include "kernels/pair_pipeline.hpp"

namespace dem::kernels {
namespace {

// Contacts [0, nc) of b (nc rounded up to kLanes is safe: pair_pipeline.hpp's padding contacts). Overwrites
// dx, dy, rsq with n_x, n_y, |x_i - x_j| and fills fx, fy, ti, tj. Reads eta_n per list entry (ForceInputs).
template <class W>
void simd_contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  using V = typename W::V;
  constexpr uint32_t L = W::kLanes;
  // First the normals, in place: a square root and two divisions per vector with nothing else in their way, so
  // the divider overlaps them across iterations; the force law below then has one square root and two
  // divisions on its critical path instead of two and four.
  for (uint32_t c = 0; c < nc; c += L) {
    const V dist = W::sqrt(W::load(b.rsq + c));
    W::store(b.dx + c, W::div(W::load(b.dx + c), dist));
    W::store(b.dy + c, W::div(W::load(b.dy + c), dist));
    W::store(b.rsq + c, dist);
  }
  const V k_n = W::set1(cp.k_n), mu = W::set1(cp.mu_p), eta_t_ratio = W::set1(cp.eta_t_ratio);
  const V zero = W::set1(0.0);
  for (uint32_t c = 0; c < nc; c += L) {
    const uint32_t *vi = b.ci + c, *vj = b.cj + c;
    const V ri = W::gather(in.radius, vi), rj = W::gather(in.radius, vj);
    const V wi = W::gather(in.omega, vi), wj = W::gather(in.omega, vj);
    const V vrx = W::sub(W::gather(in.vx, vi), W::gather(in.vx, vj));
    const V vry = W::sub(W::gather(in.vy, vi), W::gather(in.vy, vj));
    const V dist = W::load(b.rsq + c);
    const V nx = W::load(b.dx + c), ny = W::load(b.dy + c);
    const V delta = W::sub(W::add(ri, rj), dist);
    const V w_sum = W::add(W::mul(wi, ri), W::mul(wj, rj));
    // contact_force(): contact-point relative velocity, normal and tangential parts
    const V ux = W::add(vrx, W::mul(w_sum, ny));
    const V uy = W::sub(vry, W::mul(w_sum, nx));
    const V vn = W::add(W::mul(ux, nx), W::mul(uy, ny));
    // normal_damping() of the pair, kept per list entry by the pipeline (bitwise the reference's value)
    const V eta_n = W::gather(in.eta_n, b.ck + c);
    V f_n = W::sub(W::mul(k_n, delta), W::mul(eta_n, vn));
    if (cp.clip_normal) f_n = W::select(W::lt(f_n, zero), zero, f_n);
    const V vtx = W::sub(ux, W::mul(vn, nx));
    const V vty = W::sub(uy, W::mul(vn, ny));
    const V vt = W::sqrt(W::add(W::mul(vtx, vtx), W::mul(vty, vty)));
    const V cap = W::mul(mu, W::abs(f_n));
    const V visc = W::mul(W::mul(eta_t_ratio, eta_n), vt);
    const V ft = W::select(W::lt(cap, visc), cap, visc);  // std::min(visc, cap)
    const auto slip = W::gt(vt, zero);                   // F_t = 0 when v_t = 0
    const V neg_ft = W::neg(ft);
    const V ftx = W::div_or_zero(slip, W::mul(neg_ft, vtx), vt);
    const V fty = W::div_or_zero(slip, W::mul(neg_ft, vty), vt);
    const V t_cross = W::sub(W::mul(nx, fty), W::mul(ny, ftx));
    W::store(b.fx + c, W::add(W::mul(f_n, nx), ftx));
    W::store(b.fy + c, W::add(W::mul(f_n, ny), fty));
    W::store(b.ti + c, W::mul(W::neg(ri), t_cross));
    W::store(b.tj + c, W::mul(W::neg(rj), t_cross));
  }
}

}  // namespace
}  // namespace dem::kernels
