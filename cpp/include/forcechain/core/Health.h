#pragma once
/// Numerical health of a disk (docs/model.md#time-integration: a run stops on NaN, overlap beyond the limit, or a
/// disk outside the walls). Per disk and stateless, so any driver runs the same check.
#include <cmath>

#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

enum class DiskHealth { Ok, NonFinite, Escaped };

/// @param x, y centre [d]; @param vx, vy [d / tau_c], @param w [1 / tau_c];
/// @param cx, cy, half the walls' centre and half side [d]; @param walls whether to check
/// escape.
FC_HOSTDEV inline DiskHealth diskHealth(Real x, Real y, Real vx, Real vy, Real w, bool walls,
                                        Real cx, Real cy, Real half) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(vx) || !std::isfinite(vy) ||
      !std::isfinite(w))
    return DiskHealth::NonFinite;
  if (walls && (std::fabs(x - cx) > half || std::fabs(y - cy) > half)) return DiskHealth::Escaped;
  return DiskHealth::Ok;
}

}  // namespace forcechain
