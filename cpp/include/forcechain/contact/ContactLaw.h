#pragma once
/// The full pair law of SPEC §4: geometry, relative velocity at the contact point, normal
/// spring-dashpot, Cundall-Strack friction, torques; evaluatePair adds the capillary bridge.
/// Stateless apart from the history passed by reference; no arrays, no allocation.
#include "forcechain/contact/CapillaryBridge.h"
#include "forcechain/contact/CundallStrack.h"
#include "forcechain/contact/NormalSpringDashpot.h"

namespace forcechain {

/// The law of a pair known to overlap (x > 0): the part of evaluateContact that drivers
/// run over packed touching pairs. Branch-free, so such loops vectorise.
/// @param rij r_i - r_j [d], r2 = |r_ij|^2, rsum = (d_i + d_j)/2 [d]
/// @param radI, radJ radii d/2 [d]; @param v v_i - v_j [d / tau_c]
/// @param omegaI, omegaJ angular velocities [1 / tau_c]; @param mbar reduced mass [m]
/// @param xi spring [d]: 0 for a new contact; advanced in place if @p advance
/// Writes forceI, torqueI, torqueJ, fn, ft, overlap, n of @p out (fb and touching are
/// the caller's).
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
  const Real shrink = p.leverShrink * overlap;
  const Real ai = radI - shrink, aj = radJ - shrink;
  const Real vn = dot(v, n);
  const Vec2 vt = v - vn * n - (ai * omegaI + aj * omegaJ) * t;

  const Real fn = normalForce(p, overlap, vn, mbar);
  const Vec2 ft = tangentialForce(p, xi, n, vt, mbar, std::fabs(fn), dt, advance);

  const Real nxft = cross(n, ft);
  out.forceI = fn * n + ft;
  out.torqueI = -ai * nxft;
  out.torqueJ = -aj * nxft;
  out.fn = fn;
  out.ft = dot(ft, t);
  out.overlap = overlap;
  out.n = n;
}

/// Evaluate the pair (i, j). Returns false (and clears the history) when the disks do
/// not overlap; then @p out is all zeros.
/// @param mbar reduced mass m_i m_j / (m_i + m_j) [m]
/// @param advance true for a time step (history evolves), false for a read-only
///        evaluation of the current state (observables).
FC_HOSTDEV FC_INLINE bool evaluateContact(const ContactParams& p, const Body& bi, const Body& bj,
                                          Real mbar, Real dt, bool advance, ContactHistory& h,
                                          ContactResult& out) {
  const Vec2 rij = bi.r - bj.r;
  const Real r2 = norm2(rij);
  const Real rsum = bi.radius + bj.radius;
  if (!(r2 < rsum * rsum)) {
    out = ContactResult{{0, 0}, 0, 0, 0, 0, 0, {0, 0}, 0, false};
    if (advance) h = ContactHistory{{0, 0}, 0};  // a broken contact loses its spring
    return false;
  }
  // A new contact starts with xi = 0: every driver zeroes the spring of a pair that does
  // not touch, so the spring can be read without its flag (and SIMD drivers keep no flags).
  Vec2 xi = h.xi;
  touchingContact(p, rij, r2, rsum, bi.radius, bj.radius, bi.v - bj.v, bi.omega, bj.omega,
                  mbar, dt, advance, xi, out);
  if (advance) {
    h.xi = xi;
    h.flags |= kTouching;
  }
  out.fb = 0;
  out.touching = true;
  return true;
}

/// Contact law plus capillary bridge (SPEC §4). A bridge forms at a touch, acts while
/// s <= s_c (also when the disks do not overlap) and breaks beyond; it re-forms only at
/// a new touch. Returns true when any force acts.
FC_HOSTDEV FC_INLINE bool evaluatePair(const ContactParams& p, const BridgeParams& b,
                                    const Body& bi, const Body& bj, Real mbar, Real dt,
                                    bool advance, ContactHistory& h, ContactResult& out) {
  const std::uint8_t bridged = h.flags & kBridge;
  const bool touching = evaluateContact(p, bi, bj, mbar, dt, advance, h, out);
  if (!b.enabled) return touching;
  if (touching) {
    if (advance) h.flags |= kBridge;  // a touch forms (or keeps) the bridge
  } else if (!bridged) {
    return false;
  }
  const Real R = bridgeRadius(b, bi.radius, bj.radius);
  Vec2 n = out.n;
  Real s = -out.overlap;
  if (!touching) {
    const Vec2 rij = bi.r - bj.r;
    const Real r = std::sqrt(norm2(rij));
    n = (Real(1) / r) * rij;
    s = r - (bi.radius + bj.radius);
    if (s > ruptureDistance(b, R)) {  // rupture; the history is already cleared
      return false;
    }
    if (advance) h.flags = kBridge;  // the bridge survives the end of the contact
    out.n = n;
    out.overlap = -s;
  }
  const Real fb = bridgeForce(b, R, s);
  out.fb = fb;
  out.forceI = out.forceI - fb * n;  // pulls i toward j
  return true;
}

}  // namespace forcechain
