#pragma once
/// FIRE, the fast inertial relaxation engine (Bitzek, Bitzek, Gumbsch, Moseler, Gumbsch,
/// PRL 97, 170201 (2006)), docs/model.md#energy-minimised-compression: velocity Verlet
/// steps whose velocities are turned toward the force, v <- (1 - alpha) v + alpha |v| F/|F|,
/// while the power P = F . v stays positive, and zeroed when it turns negative (a restart).
/// The time step stays the run's dt (the tangential springs' increments and the walls'
/// clock need one dt): FIRE's velocity mixing and restarts without its adaptive dt.
#include <cstdint>
#include <string>

#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

struct FireParams {
  Real alphaStart = Real(0.1);  ///< mixing after a restart (Bitzek et al.'s 0.1)
  Real fAlpha = Real(0.99);     ///< alpha shrinks by this each step with P > 0 past nMin
  int nMin = 5;                 ///< steps with P > 0 before alpha shrinks
  /// converged when every disk's net force |F_i| is below this [m d / tau_c^2]
  Real forceTolerance = 0;
  std::int64_t maxSteps = 100000;  ///< give up after this many steps
};

/// What a minimisation did: steps and restarts taken, the largest net force at its end
/// [m d / tau_c^2], whether it met the tolerance, the numerical failure ("" if none),
/// and how often the elastic energy one step after a restart exceeded the energy at it
/// (beyond round-off: a relative 1e-9, and only above 1e-12 of the starting energy).
struct FireResult {
  std::int64_t steps = 0;
  std::int64_t restarts = 0;
  Real maxForce = 0;
  bool converged = false;
  std::string failure;
  std::int64_t energyRisesAfterRestart = 0;
};

/// One degree of freedom's FIRE mixing: v <- (1 - alpha) v + alpha |v| f / |F|, where
/// @p vNorm is |v| and @p invFNorm is 1 / |F| over all mixed degrees of freedom.
FC_HOSTDEV inline void fireMix(Real& v, Real f, Real alpha, Real vNorm, Real invFNorm) {
  v = (1 - alpha) * v + alpha * vNorm * f * invFNorm;
}

}  // namespace forcechain
