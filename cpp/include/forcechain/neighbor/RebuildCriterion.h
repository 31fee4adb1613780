#pragma once
/// When a Verlet list built with skin s must be rebuilt (any driver's test).
#include <cmath>
#include <cstdint>

#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// A pair's distance changes by at most disp_i + disp_j since the build: rebuild when
/// that could exceed the room the skin leaves. @p maxDisk, @p maxWall: the largest
/// displacement of an interior disk and of a wall disk since the build [d];
/// @p bridgeRange: the largest distance beyond touching at which a bridge still acts
/// [d] (that much of the skin is not free). The list's extent never changes results
/// (non-acting pairs give exact zeros), only its cost.
FC_HOSTDEV inline bool listNeedsRebuild(Real maxDisk, Real maxWall, Real skin, Real bridgeRange) {
  const Real room = skin - bridgeRange;
  return 2 * maxDisk >= room || maxDisk + maxWall >= room;
}

/// The adaptive skin (neighbor_skin = "auto"): the skin of the next list from the one
/// that just ran out after @p lasted steps. A larger skin lists more pairs (their cost
/// every step) but lasts longer (fewer rebuilds); with the disks' fastest displacement
/// u per step the list lasts (s - b) / (2u) steps, and the cost per step, a (s - b) +
/// R / lasted, is least at s - b = sqrt(2 u R / a) = sqrt(K (s - b) / lasted) with K =
/// R / a, a rebuild's cost over a listed pair's per step and unit of skin. A listed
/// pair costs more where most touch (the SIMD kernel evaluates every slot) than in a
/// dilute list (a screen skips most): @p dense picks K. Measured on the reference
/// states (N = 2000, Verlet, AVX-512): dense, 18.7 ns per particle-step at 0.15 d, 16.1
/// at 0.02-0.03 (K = 23 d steps gives 0.026); dilute, flat from 0.15 to 0.3 d and 2-5 %
/// slower at 0.1 (K = 70 gives ~0.2). The room s - b changes by at most a factor 2 per
/// rebuild and stays within [kMinRoom, kMaxRoom] and at least @p bridgeRange (b: room
/// for a bridge's reach, as the fixed skin's rule 2 b < s). Results never depend on it.
inline constexpr Real kSkinCostDense = 23;   ///< K [d steps]
inline constexpr Real kSkinCostDilute = 70;  ///< K [d steps]
inline constexpr Real kMinRoom = 0.01;       ///< [d]
inline constexpr Real kMaxRoom = 0.5;        ///< [d]
/// std::max and std::clamp by value: the std ones are host-only (nvcc refuses them in
/// device code) and take references to the constants above. Same results, same bits.
FC_HOSTDEV inline Real maxOf(Real a, Real b) { return (a < b) ? b : a; }
FC_HOSTDEV inline Real clampTo(Real v, Real lo, Real hi) { return (v < lo) ? lo : (hi < v) ? hi : v; }

FC_HOSTDEV inline Real adaptedSkin(Real skin, Real bridgeRange, std::int64_t lasted,
                                   bool dense) {
  const Real room = skin - bridgeRange;
  const Real K = dense ? kSkinCostDense : kSkinCostDilute;
  const std::int64_t steps = lasted < 1 ? std::int64_t(1) : lasted;
  const Real best = std::sqrt(K * room / static_cast<Real>(steps));
  const Real next = clampTo(best, room / 2, 2 * room);
  return bridgeRange + clampTo(next, maxOf(kMinRoom, bridgeRange), kMaxRoom);
}

}  // namespace forcechain
