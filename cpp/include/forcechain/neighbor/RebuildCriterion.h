#pragma once
/// When a Verlet list built with skin s must be rebuilt (any driver's test).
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

}  // namespace forcechain
