#pragma once
/// Everything needed to continue a run bit-identically (checkpoints), as named arrays.
/// The one state type: bound once (forcechain._core.State), saved and restored by name.
#include <cstdint>
#include <vector>

#include "forcechain/core/Real.h"

namespace forcechain {

/// Per-disk arrays in the user's order (the order the disks were given in); @c order
/// says where the engine keeps each (System::order()).
struct SystemState {
  std::int64_t step = 0;
  std::vector<Real> x, y, th, vx, vy, w;  ///< [d], [rad], [d / tau_c], [1 / tau_c]; (N,)
  /// The integrator's own arrays, opaque outside the engine: Gear r1..r4 of x, y, theta
  /// (12 N values), or the Verlet forces fx, fy, torque (3 N). Empty: the integrator
  /// starts afresh from the positions, velocities and current forces.
  std::vector<Real> gear, force;
  // history of touching or bridged pairs: interior (histWall 0, j a disk) and wall
  // (histWall 1, j a wall-disk index)
  std::vector<int> histI, histJ, histWall;
  std::vector<Real> histXi;  ///< spring [d], 2 per entry (of the pair as listed: i, j)
  std::vector<std::uint8_t> histFlags;
  // the walls' current constant-speed segment
  Real wallL0 = 0, wallT0 = 0, wallVc = 0;
  std::vector<Real> wallX0, wallY0;
  /// The engine's order: entry p is the disk kept at place p, shape (N,). Empty: the
  /// user's own order (states saved before the engine re-ordered disks).
  std::vector<int> order;
};

}  // namespace forcechain
