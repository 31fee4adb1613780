#pragma once
/// The pair law of docs/model.md#contact-law for a touching pair: geometry, relative velocity at the contact
/// point, normal spring-dashpot, Cundall-Strack friction, torques. Stateless apart from
/// the spring passed by reference; no arrays, no allocation. Drivers call it through
/// evaluateSlot (PairSlot.h), which adds the touching test, the zero-spring rule and the
/// capillary bridge.
#include "forcechain/contact/CapillaryBridge.h"
#include "forcechain/contact/CundallStrack.h"
#include "forcechain/contact/NormalSpringDashpot.h"

namespace forcechain {

/// The law of a pair known to overlap (x > 0). Branch-free, so loops over it vectorise.
/// @param rij r_i - r_j [d], r2 = |r_ij|^2, rsum = (d_i + d_j)/2 [d]
/// @param radI, radJ radii d/2 [d]; @param v v_i - v_j [d / tau_c]
/// @param omegaI, omegaJ angular velocities [1 / tau_c]; @param mbar reduced mass [m]
/// @param xi spring [d]: 0 for a new contact; advanced in place if @p advance
/// Writes forceI, torqueI, torqueJ, fn, ft, overlap, separation, n, sliding of @p out (fb
/// and touching are the caller's). @p Mode: Friction (CundallStrack.h).
template <Friction Mode = Friction::kCoulomb>
FC_HOSTDEV FC_INLINE void touchingContact(const ContactParams& p, Vec2 rij, Real r2, Real rsum,
                                          Real radI, Real radJ, Vec2 v, Real omegaI,
                                          Real omegaJ, Real mbar, Real dt, bool advance,
                                          Vec2& xi, ContactResult& out) {
  const Real r = std::sqrt(r2);
  const Vec2 n = (Real(1) / r) * rij;
  const Vec2 t = perp(n);
  const Real overlap = rsum - r;
  // lever arm: distance from the centre to the contact point (half the overlap less), or
  // the radius (less exactly 0)
  const Real ai = fmadd(-p.leverShrink, overlap, radI);
  const Real aj = fmadd(-p.leverShrink, overlap, radJ);
  // v_t = v - (v . n) n - (a_i w_i + a_j w_j) t, fused where a product meets a sum
  const Real vn = fmadd(v.x, n.x, v.y * n.y);
  const Real spin = fmadd(ai, omegaI, aj * omegaJ);
  const Vec2 vt = {fmadd(-spin, t.x, fmadd(-vn, n.x, v.x)), fmadd(-spin, t.y, fmadd(-vn, n.y, v.y))};

  const Real fn = normalForce(p, overlap, vn, mbar);
  bool sliding;
  const Vec2 ft = tangentialForce<Mode>(p, xi, n, vt, mbar, std::fabs(fn), dt, advance, sliding);

  const Real nxft = fmadd(n.x, ft.y, -(n.y * ft.x));  // n x F_t
  out.forceI = {fmadd(fn, n.x, ft.x), fmadd(fn, n.y, ft.y)};
  out.torqueI = -ai * nxft;
  out.torqueJ = -aj * nxft;
  out.fn = fn;
  out.ft = fmadd(ft.x, t.x, ft.y * t.y);
  out.overlap = overlap;
  out.separation = r - rsum;  // not -overlap: the sign of a zero differs
  out.n = n;
  out.sliding = sliding;
}

}  // namespace forcechain
