#pragma once
/// Overdamped (first-order) dynamics, docs/model.md#overdamped-dynamics: every disk moves
/// with the velocity its force gives against a drag proportional to its mass,
/// b m_i v_i = F_i and b I_i omega_i = T_i (b the drag rate [1 / tau_c]), stepped by
/// explicit Euler: v = F / (b m), then q += dt v. The velocity the pair law reads at the
/// new positions is the one that moved the disks there, so the tangential spring's
/// increment v_t dt is the tangential displacement itself.
#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// Explicit Euler on dq/dt = -(K / (b M)) q is stable while dt lambda_max(M^-1 K) / b < 2
/// (its amplification factor 1 - dt lambda / b stays above -1); the guard's number for
/// this scheme is that quotient (Observables.cc dampingNumber), with this bound.
constexpr Real kOverdampedBound = 2;

/// The velocity of a disk of inverse mass @p invMass [1 / m] under @p force
/// [m d / tau_c^2] against the drag rate 1 / @p invDrag [1 / tau_c].
FC_HOSTDEV inline Real overdampedVelocity(Real force, Real invMass, Real invDrag) {
  return force * invMass * invDrag;
}
FC_HOSTDEV inline void overdampedDrift(Real& q, Real v, Real dt) { q += dt * v; }

}  // namespace forcechain
