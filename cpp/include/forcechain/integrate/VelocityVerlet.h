#pragma once
/// Velocity Verlet as LAMMPS fix nve/sphere does it (docs/model.md#time-integration): half kick, drift, forces at
/// the new positions with the half-step velocities, half kick.
#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// Damping bound of this Verlet (forces from the half-step velocities): stable for
/// gamma dt up to 1.992 at the reference contact's omega dt = 2 pi * 0.02 (2 at omega = 0;
/// forcechain/stability.py), rounded down.
constexpr Real kVerletDampingBound = 1.99;

FC_HOSTDEV inline void verletKickDrift(Real& q, Real& v, Real accel, Real dt) {
  v += Real(0.5) * dt * accel;
  q += dt * v;
}
FC_HOSTDEV inline void verletKick(Real& v, Real accel, Real dt) { v += Real(0.5) * dt * accel; }

}  // namespace forcechain
