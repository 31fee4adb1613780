#pragma once
/// The interior disks of the CPU driver: state, properties, forces, and the packed
/// kinematics the pair loops read.
#include <vector>

#include "NeighborList.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// What the pair loops read, one cache line per disk: position [d] and velocity
/// [d / tau_c], angular velocity [1 / tau_c] at the evaluation point (Gear: predicted
/// values; Verlet: new positions, half-step velocities), radius [d].
struct Kin {
  Real x, y, vx, vy, w, rad;
};

struct Disks {
  Disks() = default;
  /// @param x, y centres [d]; @param d diameters [d]; @param m masses [m]; velocities
  /// [d / tau_c]; @param w angular velocities [1 / tau_c]; shape (N,) each.
  Disks(std::vector<Real> x, std::vector<Real> y, std::vector<Real> d, std::vector<Real> m,
        std::vector<Real> vx, std::vector<Real> vy, std::vector<Real> w);

  int size() const { return static_cast<int>(x.size()); }
  /// Pack the current state into kin (read-only evaluations use it as it is).
  void pack();
  DiskView view() const { return {x.data(), y.data(), rad.data(), m.data(), invM.data(), size()}; }

  std::vector<Real> x, y, th, vx, vy, w;  ///< state
  std::vector<Real> d, rad, m, invM, invI;  ///< diameter, radius [d], mass [m], 1/m, 1/I
  std::vector<Real> fx, fy, tq;  ///< total force [m d / tau_c^2] and torque [m d^2 / tau_c^2]
  std::vector<Kin> kin;
};

}  // namespace forcechain
