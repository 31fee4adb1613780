#include "Walls.h"

#include <cmath>
#include <stdexcept>

namespace forcechain {

Walls::Walls(const WallParams& p) : m_p(p) {
  m_inverseMass = std::isinf(p.mass) ? 0 : 1 / p.mass;
  if (!p.enabled) return;
  // ceil(L0) segments per wall: spacing L0/ceil(L0) <= 1, so the unit disks of a wall
  // touch or overlap and no interior disk can slip between them.
  const int nSeg = static_cast<int>(std::ceil(p.L0 - 1e-9));
  const Real h = p.L0 / nSeg;
  const Real lo = -Real(0.5) * p.L0;
  auto add = [&](Real ox, Real oy, int id, std::uint8_t mask) {
    m_x0.push_back(p.cx + ox);
    m_y0.push_back(p.cy + oy);
    m_id.push_back(id);
    m_mask.push_back(mask);
  };
  for (int k = 0; k <= nSeg; ++k) {  // left and right walls own the corners
    std::uint8_t corner = (k == 0 ? kBottom : 0) | (k == nSeg ? kTop : 0);
    add(lo, lo + k * h, -1, kLeft | corner);
    add(-lo, lo + k * h, -2, kRight | corner);
  }
  for (int k = 1; k < nSeg; ++k) {
    add(lo + k * h, lo, -3, kBottom);
    add(lo + k * h, -lo, -4, kTop);
  }
  placeAt(0);
}

void Walls::kinematicsAt(Real t, std::vector<Real>& x, std::vector<Real>& y,
                         std::vector<Real>& vx, std::vector<Real>& vy) const {
  const size_t nw = m_x0.size();
  x.resize(nw);
  y.resize(nw);
  vx.resize(nw);
  vy.resize(nw);
  const WallMotionAt m = wallMotionAt(m_p, t);  // once: the stores below may alias m_p
  for (size_t k = 0; k < nw; ++k) {
    Vec2 r, v;
    wallDiskAt(m_p, m, Vec2{m_x0[k], m_y0[k]}, m_id[k], r, v);
    x[k] = r.x;
    y[k] = r.y;
    vx[k] = v.x;
    vy[k] = v.y;
  }
}

void Walls::placeAt(Real t) {
  if (!m_p.enabled) return;
  kinematicsAt(t, m_xSpare, m_ySpare, m_vxSpare, m_vySpare);
  m_x.swap(m_xSpare);
  m_y.swap(m_ySpare);
  m_vx.swap(m_vxSpare);
  m_vy.swap(m_vySpare);
}

void Walls::setSpeed(Real vc, Real t) {
  if (!m_p.enabled) return;
  std::vector<Real> vx, vy;
  kinematicsAt(t, m_x0, m_y0, vx, vy);  // rebase on the current positions
  m_p.L0 = sideAt(t);
  m_p.t0 = t;
  m_p.vc = vc;
  placeAt(t);
}

void Walls::setSegment(Real L0, Real t0, Real vc, std::vector<Real> x0, std::vector<Real> y0) {
  if (!m_p.enabled) return;
  if (x0.size() != m_x0.size() || y0.size() != m_y0.size())
    throw std::invalid_argument("state holds another wall geometry");
  m_p.L0 = L0;
  m_p.t0 = t0;
  m_p.vc = vc;
  m_x0 = std::move(x0);
  m_y0 = std::move(y0);
}

}  // namespace forcechain
