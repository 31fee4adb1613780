#pragma once
/// The four walls of unit disks (docs/model.md#walls) of the CPU driver: their disks' reference
/// positions for the current constant-speed segment, and their positions and velocities
/// at the current evaluation time.
#include <cstdint>
#include <vector>

#include "forcechain/walls/WallKinematics.h"

namespace forcechain {

/// Wall-disk positions [d] and velocities [d / tau_c] of one step, shape (n_wall,) each.
struct WallView {
  const Real *x, *y, *vx, *vy;
};

class Walls {
 public:
  Walls() = default;
  /// ceil(L0) segments per wall, so that no interior disk slips between wall disks.
  explicit Walls(const WallParams& p);

  bool enabled() const { return m_p.enabled; }
  const WallParams& params() const { return m_p; }
  int count() const { return static_cast<int>(m_x0.size()); }
  Real sideAt(Real t) const { return wallSide(m_p, t); }
  /// 1 / wall mass (0 for an infinite mass) [1 / m]: the wall's part of 1 / mbar.
  Real inverseMass() const { return m_inverseMass; }

  /// Positions and velocities of every wall disk at time t [tau_c], into the arrays.
  void kinematicsAt(Real t, std::vector<Real>& x, std::vector<Real>& y, std::vector<Real>& vx,
                    std::vector<Real>& vy) const;
  /// Place the disks at time t. Into spare buffers, then swapped in: a thread of the
  /// threaded step may still read the current ones through a WallView taken before.
  void placeAt(Real t);
  /// A new segment from time t: the walls continue from where they are at speed vc.
  void setSpeed(Real vc, Real t);
  /// Restore a segment (checkpoints): side L0 at t0, speed vc, reference positions.
  void setSegment(Real L0, Real t0, Real vc, std::vector<Real> x0, std::vector<Real> y0);

  WallView view() const { return {m_x.data(), m_y.data(), m_vx.data(), m_vy.data()}; }
  const std::vector<Real>& x() const { return m_x; }
  const std::vector<Real>& y() const { return m_y; }
  const std::vector<Real>& x0() const { return m_x0; }
  const std::vector<Real>& y0() const { return m_y0; }
  const std::vector<int>& id() const { return m_id; }          ///< -1..-4 as in contacts()
  const std::vector<std::uint8_t>& mask() const { return m_mask; }  ///< WallBit membership

 private:
  WallParams m_p{};
  Real m_inverseMass = 0;
  std::vector<Real> m_x0, m_y0, m_x, m_y, m_vx, m_vy;
  std::vector<Real> m_xSpare, m_ySpare, m_vxSpare, m_vySpare;
  std::vector<int> m_id;
  std::vector<std::uint8_t> m_mask;
};

}  // namespace forcechain
