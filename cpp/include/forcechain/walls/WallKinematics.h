#pragma once
/// Prescribed wall motion (docs/model.md#walls): four walls of unit disks, side L(t) = L0 - 2 v_c (t - t0)
/// over the current constant-speed segment. Per wall disk, stateless: any driver places
/// its wall disks with these functions.
#include <cstdint>

#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"
#include "forcechain/core/Vec2.h"

namespace forcechain {

/// Wall disks have diameter 1 (docs/model.md#walls).
constexpr Real kWallRadius = 0.5;

enum class WallMotion { Homothetic, Rigid };

/// Membership of a wall disk (corner disks belong to two walls).
enum WallBit : std::uint8_t { kLeft = 1u, kRight = 2u, kBottom = 4u, kTop = 8u };

/// The current constant-speed segment of the walls and their geometry.
struct WallParams {
  bool enabled = false;
  WallMotion motion = WallMotion::Homothetic;
  Real L0 = 0;        ///< side at time t0, centre line to centre line [d]
  Real vc = 0;        ///< normal wall speed [d / tau_c]
  Real t0 = 0;        ///< start of the current segment of constant speed [tau_c]
  Real cx = 0, cy = 0;  ///< centre of the square [d]
  Real mass = 1;      ///< wall-disk mass for the reduced mass [m]; +inf allowed
};

/// Side L(t) [d] of the segment at time t [tau_c].
FC_HOSTDEV inline Real wallSide(const WallParams& W, Real t) { return W.L0 - 2 * W.vc * (t - W.t0); }

/// What every wall disk's motion at time t shares: the homothetic scale L(t)/L(t0) and
/// its rate [1 / tau_c], the rigid walls' shift [d]. Computed once per placement (a
/// division each), not per disk.
struct WallMotionAt {
  Real scale, scaleRate, shift;
};
FC_HOSTDEV inline WallMotionAt wallMotionAt(const WallParams& W, Real t) {
  return {wallSide(W, t) / W.L0, -2 * W.vc / W.L0, W.vc * (t - W.t0)};
}

/// Position [d] and velocity [d / tau_c] at the time of @p m (wallMotionAt) of the wall
/// disk that sat at @p r0 at the segment's start; @p wallId -1..-4 (left, right,
/// bottom, top; corners go with left and right).
FC_HOSTDEV inline void wallDiskAt(const WallParams& W, const WallMotionAt& m, Vec2 r0,
                                  int wallId, Vec2& r, Vec2& v) {
  if (W.motion == WallMotion::Homothetic) {
    // r_w(t) = c + (r_w(t0) - c) L(t)/L(t0), exact derivative for the velocity
    const Real s = m.scale;
    const Real ds = m.scaleRate;
    const Real ox = r0.x - W.cx, oy = r0.y - W.cy;
    r = Vec2{W.cx + ox * s, W.cy + oy * s};
    v = Vec2{ox * ds, oy * ds};
  } else {
    // rigid: each wall translates along its inward normal
    const Real shift = m.shift;
    const Real ux = wallId == -1 ? Real(1) : wallId == -2 ? Real(-1) : Real(0);
    const Real uy = wallId == -3 ? Real(1) : wallId == -4 ? Real(-1) : Real(0);
    r = Vec2{r0.x + ux * shift, r0.y + uy * shift};
    v = Vec2{ux * W.vc, uy * W.vc};
  }
}

/// The same for one disk at time t [tau_c].
FC_HOSTDEV inline void wallDiskAt(const WallParams& W, Vec2 r0, int wallId, Real t, Vec2& r,
                                  Vec2& v) {
  wallDiskAt(W, wallMotionAt(W, t), r0, wallId, r, v);
}

}  // namespace forcechain
