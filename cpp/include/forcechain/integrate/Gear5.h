#pragma once
/// 5-value Gear predictor-corrector for one coordinate, docs/model.md#time-integration, in scaled form
/// r0 = q, r1 = q' dt, r2 = q'' dt^2/2, r3 = q''' dt^3/6, r4 = q'''' dt^4/24.
#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// Corrector coefficients (c0, 3/4, 1, 1/2, 1/12); c0 = 19/90 (velocity-dependent forces)
/// or 19/120 (Gear 1971, Allen & Tildesley table E.2).
struct GearCoefficients {
  Real c0, c1, c2, c3, c4;
};
inline GearCoefficients gearCoefficients(Real c0) {
  return {c0, Real(3) / 4, Real(1), Real(1) / 2, Real(1) / 12};
}

/// The 4-value scheme (docs/model.md#time-integration `gear4`: r0..r3, corrector (1/6, 5/6, 1, 1/3)), run by the
/// 5-value loops below with r4 = 0 and c4 = 0. Every term r4 adds is an exact +0, so each
/// step is the 4-value Taylor predictor and corrector to the last bit.
inline GearCoefficients gear4Coefficients() {
  return {Real(1) / 6, Real(5) / 6, Real(1), Real(1) / 3, Real(0)};
}

/// Damping bounds: the largest gamma dt at which the scheme is stable on
/// q'' = -gamma q' - omega^2 q for every omega dt up to that of the reference contact,
/// 2 pi * 0.02 (forcechain/stability.py; 0.300 and 0.5455 at omega = 0), rounded down.
/// Either c0 (19/90, 19/120) gives 0.296.
constexpr Real kGear5DampingBound = 0.295;
constexpr Real kGear4DampingBound = 0.54;

/// Taylor (Pascal-triangle) prediction in place.
FC_HOSTDEV inline void gearPredict(Real& r0, Real& r1, Real& r2, Real& r3, Real r4) {
  r0 += r1 + r2 + r3 + r4;
  r1 += 2 * r2 + 3 * r3 + 4 * r4;
  r2 += 3 * r3 + 6 * r4;
  r3 += 4 * r4;
}

/// Correction with D = a dt^2/2 - r2_pred; @p halfDt2 is dt^2/2.
FC_HOSTDEV inline void gearCorrect(const GearCoefficients& c, Real accel, Real halfDt2, Real& r0,
                                   Real& r1, Real& r2, Real& r3, Real& r4) {
  const Real D = accel * halfDt2 - r2;
  r0 += c.c0 * D;
  r1 += c.c1 * D;
  r2 += c.c2 * D;
  r3 += c.c3 * D;
  r4 += c.c4 * D;
}

}  // namespace forcechain
