#pragma once
/// Velocity Verlet as LAMMPS fix nve/sphere does it (SPEC §5): half kick, drift, forces at
/// the new positions with the half-step velocities, half kick.
#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

FC_HOSTDEV inline void verletKickDrift(Real& q, Real& v, Real accel, Real dt) {
  v += Real(0.5) * dt * accel;
  q += dt * v;
}
FC_HOSTDEV inline void verletKick(Real& v, Real accel, Real dt) { v += Real(0.5) * dt * accel; }

}  // namespace forcechain
