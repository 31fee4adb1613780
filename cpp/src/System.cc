#include "System.h"

#include "Multiversion.h"

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forcechain/analysis/Percolation.h"
#include "forcechain/integrate/VelocityVerlet.h"

namespace forcechain {

namespace {

/// Gear predictor over disks [b, e) of one coordinate (restrict: vectorisable; the
/// integrator loops are multi-versioned like the contact kernel).
FC_INLINE void gearPredictRangeBody(int b, int e, Real* __restrict r0, Real* __restrict r1,
                                    Real* __restrict r2, Real* __restrict r3,
                                    const Real* __restrict r4) {
  for (int i = b; i < e; ++i) gearPredict(r0[i], r1[i], r2[i], r3[i], r4[i]);
}
FC_MULTIVERSION(void, gearPredictRange,
                (int b, int e, Real* __restrict r0, Real* __restrict r1, Real* __restrict r2,
                 Real* __restrict r3, const Real* __restrict r4),
                (b, e, r0, r1, r2, r3, r4))

/// Gear corrector over disks [b, e) of one coordinate; also writes the velocity.
FC_INLINE void gearCorrectRangeBody(int b, int e, const GearCoefficients& c, Real halfDt2,
                                    Real invDt, const Real* __restrict force,
                                    const Real* __restrict invMass, Real* __restrict r0,
                                    Real* __restrict r1, Real* __restrict r2,
                                    Real* __restrict r3, Real* __restrict r4,
                                    Real* __restrict v) {
  for (int i = b; i < e; ++i) {
    gearCorrect(c, force[i] * invMass[i], halfDt2, r0[i], r1[i], r2[i], r3[i], r4[i]);
    v[i] = r1[i] * invDt;
  }
}
FC_MULTIVERSION(void, gearCorrectRange,
                (int b, int e, const GearCoefficients& c, Real halfDt2, Real invDt,
                 const Real* __restrict force, const Real* __restrict invMass,
                 Real* __restrict r0, Real* __restrict r1, Real* __restrict r2,
                 Real* __restrict r3, Real* __restrict r4, Real* __restrict v),
                (b, e, c, halfDt2, invDt, force, invMass, r0, r1, r2, r3, r4, v))

FC_INLINE void verletKickDriftRangeBody(int b, int e, Real dt, const Real* __restrict force,
                                        const Real* __restrict invMass, Real* __restrict q,
                                        Real* __restrict v) {
  for (int i = b; i < e; ++i) verletKickDrift(q[i], v[i], force[i] * invMass[i], dt);
}
FC_MULTIVERSION(void, verletKickDriftRange,
                (int b, int e, Real dt, const Real* __restrict force,
                 const Real* __restrict invMass, Real* __restrict q, Real* __restrict v),
                (b, e, dt, force, invMass, q, v))

FC_INLINE void verletKickRangeBody(int b, int e, Real dt, const Real* __restrict force,
                                   const Real* __restrict invMass, Real* __restrict v) {
  for (int i = b; i < e; ++i) verletKick(v[i], force[i] * invMass[i], dt);
}
FC_MULTIVERSION(void, verletKickRange,
                (int b, int e, Real dt, const Real* __restrict force,
                 const Real* __restrict invMass, Real* __restrict v),
                (b, e, dt, force, invMass, v))
constexpr std::int64_t kHealthEvery = 1024;  // steps between numerical-health checks
constexpr int kMinDisksThreaded = 1000;  // fewer disks: one thread (barriers would dominate)
}  // namespace

Real dampingBound(Integrator integrator) {
  switch (integrator) {
    case Integrator::Gear: return kGear5DampingBound;
    case Integrator::Gear4: return kGear4DampingBound;
    default: return kVerletDampingBound;
  }
}

System::System(const SystemParams& params, std::vector<Real> x, std::vector<Real> y,
               std::vector<Real> d, std::vector<Real> m, std::vector<Real> vx,
               std::vector<Real> vy, std::vector<Real> w)
    : m_p(params),
      m_N(static_cast<int>(x.size())),
      m_x(std::move(x)),
      m_y(std::move(y)),
      m_vx(std::move(vx)),
      m_vy(std::move(vy)),
      m_w(std::move(w)),
      m_d(std::move(d)),
      m_m(std::move(m)) {
  const size_t N = m_N;
  if (m_y.size() != N || m_d.size() != N || m_m.size() != N || m_vx.size() != N ||
      m_vy.size() != N || m_w.size() != N)
    throw std::invalid_argument("all particle arrays must have the same length");
  m_th.assign(N, 0);
  m_rad.resize(N);
  m_invM.resize(N);
  m_invI.resize(N);
  for (size_t i = 0; i < N; ++i) {
    m_rad[i] = Real(0.5) * m_d[i];
    m_invM[i] = 1 / m_m[i];
    m_invI[i] = 1 / (m_m[i] * m_d[i] * m_d[i] / 8);  // uniform disk, I = m d^2 / 8 (SPEC §2)
  }
  m_fx.assign(N, 0);
  m_fy.assign(N, 0);
  m_tq.assign(N, 0);
  m_gear.assign(12 * N, 0);
  m_gc = m_p.integrator == Integrator::Gear4 ? gear4Coefficients() : gearCoefficients(m_p.gearC0);
  m_wallMbarFactor = std::isinf(m_p.walls.mass) ? 0 : 1 / m_p.walls.mass;
  buildWalls();
  placeWalls(0);
  initIntegrator();
}

// ---------------------------------------------------------------- walls (SPEC §3)

void System::buildWalls() {
  if (!m_p.walls.enabled) return;
  const WallParams& W = m_p.walls;
  // ceil(L0) segments per wall: spacing L0/ceil(L0) <= 1, so the unit disks of a wall
  // touch or overlap and no interior disk can slip between them.
  const int nSeg = static_cast<int>(std::ceil(W.L0 - 1e-9));
  const Real h = W.L0 / nSeg;
  const Real lo = -Real(0.5) * W.L0;
  auto add = [&](Real ox, Real oy, int id, std::uint8_t mask) {
    m_wx0.push_back(W.cx + ox);
    m_wy0.push_back(W.cy + oy);
    m_wallId.push_back(id);
    m_wallMask.push_back(mask);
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
  const size_t nw = m_wx0.size();
  m_wx.resize(nw);
  m_wy.resize(nw);
  m_wvx.resize(nw);
  m_wvy.resize(nw);
  m_wxSpare.resize(nw);
  m_wySpare.resize(nw);
  m_wvxSpare.resize(nw);
  m_wvySpare.resize(nw);
}

void System::wallKinematics(Real t, std::vector<Real>& wx, std::vector<Real>& wy,
                            std::vector<Real>& wvx, std::vector<Real>& wvy) const {
  const WallParams& W = m_p.walls;
  const size_t nw = m_wx0.size();
  wx.resize(nw);
  wy.resize(nw);
  wvx.resize(nw);
  wvy.resize(nw);
  if (W.motion == WallMotion::Homothetic) {
    // r_w(t) = c + (r_w(t0) - c) L(t)/L(t0), exact derivative for the velocity
    const Real s = sideAt(t) / W.L0;
    const Real ds = -2 * W.vc / W.L0;
    for (size_t k = 0; k < nw; ++k) {
      const Real ox = m_wx0[k] - W.cx, oy = m_wy0[k] - W.cy;
      wx[k] = W.cx + ox * s;
      wy[k] = W.cy + oy * s;
      wvx[k] = ox * ds;
      wvy[k] = oy * ds;
    }
  } else {
    // rigid: each wall translates along its normal (corner disks go with left/right)
    const Real shift = W.vc * (t - W.t0);
    for (size_t k = 0; k < nw; ++k) {
      Real ux = 0, uy = 0;
      switch (m_wallId[k]) {
        case -1: ux = 1; break;
        case -2: ux = -1; break;
        case -3: uy = 1; break;
        default: uy = -1; break;
      }
      wx[k] = m_wx0[k] + ux * shift;
      wy[k] = m_wy0[k] + uy * shift;
      wvx[k] = ux * W.vc;
      wvy[k] = uy * W.vc;
    }
  }
}

void System::setWallSpeed(Real vc) {
  if (!m_p.walls.enabled) return;
  wallKinematics(time(), m_wx0, m_wy0, m_wvx, m_wvy);  // rebase on the current positions
  m_p.walls.L0 = side();
  m_p.walls.t0 = time();
  m_p.walls.vc = vc;
  placeWalls(time());
}

void System::placeWalls(Real t) {
  // Into the spare buffers, then swap: a thread of the threaded step may still read the
  // current ones (through a WallView taken before the last barrier) while they move.
  if (!m_p.walls.enabled) return;
  wallKinematics(t, m_wxSpare, m_wySpare, m_wvxSpare, m_wvySpare);
  m_wx.swap(m_wxSpare);
  m_wy.swap(m_wySpare);
  m_wvx.swap(m_wvxSpare);
  m_wvy.swap(m_wvySpare);
}

// ---------------------------------------------------------------- neighbour list

void System::rebuildNeighbors() {
  const int N = m_N;
  const Real skin = m_p.skin;
  Real dmax = 0;
  for (int i = 0; i < N; ++i) dmax = std::max(dmax, m_d[i]);
  Real xmin = std::numeric_limits<Real>::max(), ymin = xmin;
  Real xmax = -xmin, ymax = -xmin;
  auto extend = [&](Real px, Real py) {
    xmin = std::min(xmin, px);
    xmax = std::max(xmax, px);
    ymin = std::min(ymin, py);
    ymax = std::max(ymax, py);
  };
  std::vector<Real> px(N), py(N);
  for (int i = 0; i < N; ++i) {
    px[i] = m_kin[i].x;
    py[i] = m_kin[i].y;
    extend(px[i], py[i]);
  }
  const int nw = wallDiskCount();
  for (int k = 0; k < nw; ++k) extend(m_wx[k], m_wy[k]);
  if (N == 0) return;
  const Real cell = std::max(dmax, 2 * kWallRadius) + skin;
  m_cells.build(px.data(), py.data(), N, xmin, ymin, xmax, ymax, cell);
  if (nw) m_wallCells.build(m_wx.data(), m_wy.data(), nw, xmin, ymin, xmax, ymax, cell);

  // The old history, looked up by (i, j) while the new rows are filled.
  std::vector<int> oldStart = std::move(m_rowStart), oldNbr = std::move(m_nbr);
  std::vector<ContactHistory> oldHist = std::move(m_hist);
  std::vector<int> oldWStart = std::move(m_wRowStart), oldWNbr = std::move(m_wNbr);
  std::vector<ContactHistory> oldWHist = std::move(m_wHist);
  const bool haveOld = !oldStart.empty();
  auto carry = [](const std::vector<int>& start, const std::vector<int>& nbr,
                  const std::vector<ContactHistory>& hist, int i, int j) {
    // rows are sorted: binary search
    auto b = nbr.begin() + start[i], e = nbr.begin() + start[i + 1];
    auto it = std::lower_bound(b, e, j);
    if (it != e && *it == j) return hist[it - nbr.begin()];
    return ContactHistory{{0, 0}, 0};
  };

  m_rowStart.assign(N + 1, 0);
  m_wRowStart.assign(N + 1, 0);
  m_nbr.clear();
  m_wNbr.clear();
  m_hist.clear();
  m_wHist.clear();
  m_pairMbar.clear();
  m_wMbar.clear();
  std::vector<int> row;
  for (int i = 0; i < N; ++i) {
    row.clear();
    const Real xi = px[i], yi = py[i], ri = m_rad[i];
    m_cells.forEachNear(xi, yi, [&](int j) {
      if (j <= i) return;
      const Real dx = xi - px[j], dy = yi - py[j], rc = ri + m_rad[j] + skin;
      if (dx * dx + dy * dy < rc * rc) row.push_back(j);
    });
    std::sort(row.begin(), row.end());
    for (int j : row) {
      m_nbr.push_back(j);
      m_pairMbar.push_back(m_m[i] * m_m[j] / (m_m[i] + m_m[j]));
      m_hist.push_back(haveOld ? carry(oldStart, oldNbr, oldHist, i, j)
                               : ContactHistory{{0, 0}, 0});
    }
    m_rowStart[i + 1] = static_cast<int>(m_nbr.size());
    if (nw) {
      row.clear();
      const Real rc = ri + kWallRadius + skin;
      m_wallCells.forEachNear(xi, yi, [&](int k) {
        const Real dx = xi - m_wx[k], dy = yi - m_wy[k];
        if (dx * dx + dy * dy < rc * rc) row.push_back(k);
      });
      std::sort(row.begin(), row.end());
      for (int k : row) {
        m_wNbr.push_back(k);
        m_wMbar.push_back(1 / (m_invM[i] + m_wallMbarFactor));
        m_wHist.push_back(haveOld ? carry(oldWStart, oldWNbr, oldWHist, i, k)
                                  : ContactHistory{{0, 0}, 0});
      }
    }
    m_wRowStart[i + 1] = static_cast<int>(m_wNbr.size());
  }
  // reverse index: for disk j, the pair slots (i, j) with i < j, in increasing slot order
  const size_t P = m_nbr.size();
  m_revStart.assign(N + 1, 0);
  for (size_t k = 0; k < P; ++k) ++m_revStart[m_nbr[k] + 1];
  for (int i = 0; i < N; ++i) m_revStart[i + 1] += m_revStart[i];
  m_revPair.resize(P);
  std::vector<int> fill(m_revStart.begin(), m_revStart.end() - 1);
  for (size_t k = 0; k < P; ++k) m_revPair[fill[m_nbr[k]]++] = static_cast<int>(k);
  m_pairI.resize(P);
  for (int i = 0; i < N; ++i)
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) m_pairI[k] = i;
  m_pOverlap.assign(P, 0);
  m_pfx.assign(P, 0);
  m_pfy.assign(P, 0);
  m_pti.assign(P, 0);
  m_ptj.assign(P, 0);
  m_refX = std::move(px);
  m_refY = std::move(py);
  m_wRefX = m_wx;
  m_wRefY = m_wy;
  m_listValid = true;
  ++m_rebuilds;
}

void System::maybeRebuild() {
  if (!m_listValid) return rebuildNeighbors();
  if (needsRebuild(std::sqrt(maxDisplacement2(0, m_N)))) rebuildNeighbors();
}

Real System::maxDisplacement2(int b, int e) const {
  // largest squared displacement of disks [b, e) since the list was built [d^2]
  Real d2 = 0;
  for (int i = b; i < e; ++i) {
    const Real dx = m_kin[i].x - m_refX[i], dy = m_kin[i].y - m_refY[i];
    d2 = std::max(d2, dx * dx + dy * dy);
  }
  return d2;
}

bool System::needsRebuild(Real maxI) const {
  // A pair's distance changes by at most disp_i + disp_j since the build: rebuild when
  // that could exceed the skin. The list's extent never changes results (forces of
  // non-touching pairs are exact zeros, rows are sorted), only its cost.
  Real maxW = 0;
  for (int k = 0; k < wallDiskCount(); ++k) {
    const Real dx = m_wx[k] - m_wRefX[k], dy = m_wy[k] - m_wRefY[k];
    maxW = std::max(maxW, dx * dx + dy * dy);
  }
  maxW = std::sqrt(maxW);
  // bridges act up to s_c beyond touching: that much of the skin is not free
  const Real room = m_p.skin - m_p.bridgeRange;
  return 2 * maxI >= room || maxI + maxW >= room;
}

void System::neighborPairs(std::vector<int>& pi, std::vector<int>& pj, std::vector<int>& wi,
                           std::vector<int>& wj) const {
  pi.clear(); pj.clear(); wi.clear(); wj.clear();
  if (m_rowStart.empty()) return;
  for (int i = 0; i < m_N; ++i) {
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) {
      pi.push_back(i);
      pj.push_back(m_nbr[k]);
    }
    for (int k = m_wRowStart[i]; k < m_wRowStart[i + 1]; ++k) {
      wi.push_back(i);
      wj.push_back(m_wNbr[k]);
    }
  }
}

// ---------------------------------------------------------------- forces (SPEC §4)

// Every path sums the contributions to a disk in one fixed order: pairs (k, i) with
// k < i in increasing k, then its own pairs (i, j) in increasing j, then its walls. So
// the serial and the threaded paths give the same bits. Pairs that do not touch add
// nothing (or exact zeros, which never change a sum that started at +0).

void System::computeForces(bool advance) {
  // one thread: the direct-scatter path (the threaded step has its own, same bits)
  maybeRebuild();
  Real maxOverlap = 0;
  m_p.bridge.enabled ? forcesSerial<true>(advance, maxOverlap)
                     : forcesSerial<false>(advance, maxOverlap);
  m_maxOverlapSeen = std::max(m_maxOverlapSeen, maxOverlap);
}

namespace {
inline Body bodyOf(const Real* k) { return Body{{k[0], k[1]}, {k[2], k[3]}, k[4], k[5]}; }

/// The pair law: with bridges (Wet) or the plain contact law.
template <bool Wet>
FC_INLINE bool pairLaw(const ContactParams& cp, const BridgeParams& bp, const Body& bi,
                       const Body& bj, Real mbar, Real dt, bool advance, ContactHistory& h,
                       ContactResult& c) {
  if constexpr (Wet)
    return evaluatePair(cp, bp, bi, bj, mbar, dt, advance, h, c);
  else
    return evaluateContact(cp, bi, bj, mbar, dt, advance, h, c);
}

/// A spring or a flag to clear when the pair stops acting.
FC_INLINE bool hasHistory(const ContactHistory& h) { return h.flags || h.xi.x != 0 || h.xi.y != 0; }

/// The SIMD kernel pays off where at least this share of the listed pairs touch (dense
/// 0.82: ~70 %; the dilute start: ~0). Only the cost depends on it, never the bits.
FC_INLINE bool isDense(int touching, int listed) { return 4 * touching >= listed && listed > 0; }

/// Can the pair act? Touching, or (Wet) joined by a bridge.
template <bool Wet>
FC_INLINE bool mayAct(Real r2, Real rs, const ContactHistory& h) {
  if constexpr (Wet)
    return r2 < rs * rs || (h.flags & kBridge);
  else
    return r2 < rs * rs;
}
}  // namespace

template <bool Wet>
void System::wallForces(int i, const WallView& walls, bool advance, Real& fx, Real& fy, Real& tq,
                        Real& maxOverlap) {
  const ContactParams& cp = m_p.contact;
  const Body bi = bodyOf(&m_kin[i].x);
  for (int k = m_wRowStart[i]; k < m_wRowStart[i + 1]; ++k) {
    const int w = m_wNbr[k];
    const Body bw{{walls.x[w], walls.y[w]}, {walls.vx[w], walls.vy[w]}, 0, kWallRadius};
    ContactHistory& h = m_wHist[k];
    ContactHistory hl = h;
    ContactResult c;
    if (pairLaw<Wet>(cp, m_p.bridge, bi, bw, m_wMbar[k], m_p.dt, advance, hl, c)) {
      fx += c.forceI.x;
      fy += c.forceI.y;
      tq += c.torqueI;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
    if (advance) h = hl;
  }
}

SlotArrays System::slotArrays() {
  return SlotArrays{&m_kin[0].x,  m_pairI.data(), m_nbr.data(), m_pairMbar.data(),
                    m_hist.data(), m_pfx.data(),   m_pfy.data(), m_pti.data(),
                    m_ptj.data(),  m_pOverlap.data()};
}

template <bool Wet>
bool System::scalarRows(int b, int e, const WallView& walls, bool advance, Real& maxOverlap) {
  // The pair loop of rows [b, e), one pair at a time with direct scatter (Newton's third
  // law): the wet path, and the dry one where few listed pairs touch. The forces must
  // start at zero. Returns whether the rows are dense enough for the SIMD kernel.
  const ContactParams cp = m_p.contact;
  const BridgeParams bridge = m_p.bridge;
  const Real dt = m_p.dt;
  const Real* __restrict kin = &m_kin[0].x;
  const int* __restrict rowStart = m_rowStart.data();
  const int* __restrict nbr = m_nbr.data();
  const Real* __restrict pairMbar = m_pairMbar.data();
  ContactHistory* __restrict hist = m_hist.data();
  Real* __restrict Fx = m_fx.data();
  Real* __restrict Fy = m_fy.data();
  Real* __restrict Tq = m_tq.data();
  int touching = 0;
  for (int i = b; i < e; ++i) {
    const Body bi = bodyOf(kin + 6 * i);
    Real fx = Fx[i], fy = Fy[i], tq = Tq[i];  // pairs (k, i), k < i, are already in
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
      const int j = nbr[k];
      const Real* kj = kin + 6 * j;
      const Real dx = bi.r.x - kj[0], dy = bi.r.y - kj[1], rs = bi.radius + kj[5];
      if (!mayAct<Wet>(dx * dx + dy * dy, rs, hist[k])) {  // the common case
        if (advance && hasHistory(hist[k])) hist[k] = ContactHistory{{0, 0}, 0};
        continue;
      }
      ++touching;
      ContactHistory hl = hist[k];
      ContactResult c;
      const bool acts = pairLaw<Wet>(cp, bridge, bi, bodyOf(kj), pairMbar[k], dt, advance, hl, c);
      if (advance) hist[k] = hl;
      if (Wet && !acts) continue;  // a bridge that ruptured this step
      fx += c.forceI.x;
      fy += c.forceI.y;
      tq += c.torqueI;
      Fx[j] -= c.forceI.x;
      Fy[j] -= c.forceI.y;
      Tq[j] += c.torqueJ;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
    if (m_wRowStart[i] != m_wRowStart[i + 1]) wallForces<Wet>(i, walls, advance, fx, fy, tq, maxOverlap);
    Fx[i] = fx;
    Fy[i] = fy;
    Tq[i] = tq;
  }
  return isDense(touching, rowStart[e] - rowStart[b]);
}

template <bool Wet>
void System::forcesSerial(bool advance, Real& maxOverlap) {
  // Dry and dense (at least 1 in 4 listed pairs touched at the last step): the SIMD
  // kernel writes every slot's result, then each disk gathers its sum in the fixed order
  // (the threaded step's two phases, on one thread). Otherwise (wet, or dilute) the
  // scalar loop. Same law, same order, same bits.
  const int N = m_N;
  const WallView walls = wallView();
  if (!Wet && m_serialDense) {
    pairSlots<false>(0, N, advance, maxOverlap, m_serialDense);
    gatherRows<false>(0, N, walls, advance, maxOverlap);
    return;
  }
  std::fill(m_fx.begin(), m_fx.end(), Real(0));
  std::fill(m_fy.begin(), m_fy.end(), Real(0));
  std::fill(m_tq.begin(), m_tq.end(), Real(0));
  const bool dense = scalarRows<Wet>(0, N, walls, advance, maxOverlap);
  if (!Wet) m_serialDense = dense;
}

template <bool Wet>
void System::pairSlots(int b, int e, bool advance, Real& maxOverlap, std::uint8_t& dense) {
  // The slots of rows [b, e), each written by exactly one thread. Dry and dense: the SIMD
  // kernel; else one pair at a time (same law, same bits). @p dense: this thread's
  // choice, updated from the share of touching pairs.
  const ContactParams cp = m_p.contact;
  const BridgeParams bridge = m_p.bridge;
  const Real dt = m_p.dt;
  const int kb = m_rowStart[b], ke = m_rowStart[e];
  if constexpr (!Wet) {
    if (dense) {
      const SlotArrays A = slotArrays();
      maxOverlap = std::max(maxOverlap, evaluateSlots(cp, dt, advance, kb, ke, A));
      int touching = 0;
      for (int k = kb; k < ke; ++k) touching += A.overlap[k] > 0;
      dense = isDense(touching, ke - kb);
      return;
    }
  }
  int touching = 0;
  const Real* kin = &m_kin[0].x;
  for (int i = b; i < e; ++i) {
    const Body bi = bodyOf(kin + 6 * i);
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) {
      const int j = m_nbr[k];
      const Real* kj = kin + 6 * j;
      const Real dx = bi.r.x - kj[0], dy = bi.r.y - kj[1], rs = bi.radius + kj[5];
      ContactHistory& h = m_hist[k];
      if (!mayAct<Wet>(dx * dx + dy * dy, rs, h)) {
        if (advance && hasHistory(h)) h = ContactHistory{{0, 0}, 0};
        m_pfx[k] = m_pfy[k] = m_pti[k] = m_ptj[k] = 0;
        continue;
      }
      ++touching;
      ContactHistory hl = h;
      ContactResult c;
      pairLaw<Wet>(cp, bridge, bi, bodyOf(kj), m_pairMbar[k], dt, advance, hl, c);
      if (advance) h = hl;
      m_pfx[k] = c.forceI.x;
      m_pfy[k] = c.forceI.y;
      m_pti[k] = c.torqueI;
      m_ptj[k] = c.torqueJ;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
  }
  if constexpr (!Wet) dense = isDense(touching, ke - kb);
}

template <bool Wet>
void System::gatherRows(int b, int e, const WallView& walls, bool advance, Real& maxOverlap) {
  // per-disk sums in the fixed order: pairs (k, i) in increasing k, own pairs, walls
  for (int i = b; i < e; ++i) {
    Real fx = 0, fy = 0, tq = 0;
    for (int r = m_revStart[i]; r < m_revStart[i + 1]; ++r) {
      const int k = m_revPair[r];
      fx -= m_pfx[k];
      fy -= m_pfy[k];
      tq += m_ptj[k];
    }
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) {
      fx += m_pfx[k];
      fy += m_pfy[k];
      tq += m_pti[k];
    }
    if (m_wRowStart[i] != m_wRowStart[i + 1]) wallForces<Wet>(i, walls, advance, fx, fy, tq, maxOverlap);
    m_fx[i] = fx;
    m_fy[i] = fy;
    m_tq[i] = tq;
  }
}

void System::currentForces(std::vector<Real>& fx, std::vector<Real>& fy, std::vector<Real>& tq) {
  std::vector<Real> keepX = m_fx, keepY = m_fy, keepT = m_tq;
  const Real keepOverlap = m_maxOverlapSeen;
  computeForces(false);
  fx.swap(m_fx);
  fy.swap(m_fy);
  tq.swap(m_tq);
  m_fx = std::move(keepX);
  m_fy = std::move(keepY);
  m_tq = std::move(keepT);
  m_maxOverlapSeen = keepOverlap;
}

// ---------------------------------------------------------------- integration (SPEC §5)

void System::packKinematics() {
  m_kin.resize(m_N);
  for (int i = 0; i < m_N; ++i) m_kin[i] = Kin{m_x[i], m_y[i], m_vx[i], m_vy[i], m_w[i], m_rad[i]};
}

void System::initIntegrator() {
  // Forces of the initial state without advancing the history (as LAMMPS's setup).
  packKinematics();
  computeForces(false);
  if (usesGear()) {
    const Real dt = m_p.dt, h2 = Real(0.5) * dt * dt;
    for (int i = 0; i < m_N; ++i) {
      Real* g = m_gear.data();
      const size_t N = m_N;
      g[0 * N + i] = m_vx[i] * dt;
      g[4 * N + i] = m_vy[i] * dt;
      g[8 * N + i] = m_w[i] * dt;
      g[1 * N + i] = m_fx[i] * m_invM[i] * h2;
      g[5 * N + i] = m_fy[i] * m_invM[i] * h2;
      g[9 * N + i] = m_tq[i] * m_invI[i] * h2;
      for (int b : {2, 3, 6, 7, 10, 11}) g[b * N + i] = 0;
    }
  }
}

void System::predictRange(int b, int e) {
  // Gear: predict; Verlet: kick and drift. Then pack the kinematics the forces see.
  const size_t N = m_N;
  const Real dt = m_p.dt, invDt = 1 / dt;
  Real* q[3] = {m_x.data(), m_y.data(), m_th.data()};
  Real* v[3] = {m_vx.data(), m_vy.data(), m_w.data()};
  const Real* a[3] = {m_fx.data(), m_fy.data(), m_tq.data()};
  const Real* inv[3] = {m_invM.data(), m_invM.data(), m_invI.data()};
  Kin* __restrict kin = m_kin.data();
  const Real* __restrict rad = m_rad.data();
  if (usesGear()) {
    // one coordinate at a time over contiguous arrays: these loops vectorise
    Real* G = m_gear.data();
    for (int c = 0; c < 3; ++c) {
      Real* g = G + 4 * c * N;
      gearPredictRange(b, e, q[c], g, g + N, g + 2 * N, g + 3 * N);
    }
    const Real* __restrict x = q[0];
    const Real* __restrict y = q[1];
    for (int i = b; i < e; ++i)  // forces see the predicted positions and velocities
      kin[i] = Kin{x[i], y[i], G[i] * invDt, G[4 * N + i] * invDt, G[8 * N + i] * invDt, rad[i]};
  } else {
    for (int c = 0; c < 3; ++c) verletKickDriftRange(b, e, dt, a[c], inv[c], q[c], v[c]);
    const Real *__restrict x = q[0], *__restrict y = q[1];
    const Real *__restrict vx = v[0], *__restrict vy = v[1], *__restrict w = v[2];
    for (int i = b; i < e; ++i) kin[i] = Kin{x[i], y[i], vx[i], vy[i], w[i], rad[i]};
  }
}

void System::correctRange(int b, int e) {
  // Gear: correct (and write the velocities); Verlet: the second half kick
  const size_t N = m_N;
  const Real dt = m_p.dt, invDt = 1 / dt, h2 = Real(0.5) * dt * dt;
  Real* q[3] = {m_x.data(), m_y.data(), m_th.data()};
  Real* v[3] = {m_vx.data(), m_vy.data(), m_w.data()};
  const Real* a[3] = {m_fx.data(), m_fy.data(), m_tq.data()};
  const Real* inv[3] = {m_invM.data(), m_invM.data(), m_invI.data()};
  if (usesGear()) {
    Real* G = m_gear.data();
    for (int c = 0; c < 3; ++c) {
      Real* g = G + 4 * c * N;
      gearCorrectRange(b, e, m_gc, h2, invDt, a[c], inv[c], q[c], g, g + N, g + 2 * N, g + 3 * N,
                       v[c]);
    }
  } else {
    for (int c = 0; c < 3; ++c) verletKickRange(b, e, dt, a[c], inv[c], v[c]);
  }
}

std::string System::step(std::int64_t n) {
#if defined(_OPENMP)
  // Threads pay off only with enough disks per thread (a step must outweigh ~2 barriers).
  if (omp_get_max_threads() > 1 && m_N >= kMinDisksThreaded) return stepThreaded(n);
#endif
  const Real dt = m_p.dt;
  for (std::int64_t s = 0; s < n; ++s) {
    const Real tNext = (m_step + 1) * dt;
    predictRange(0, m_N);
    placeWalls(tNext);
    computeForces(true);
    correctRange(0, m_N);
    ++m_step;
    if ((m_step % kHealthEvery) == 0 || s + 1 == n) {
      std::string err = health();
      if (!err.empty()) {
        packKinematics();
        return err;
      }
    }
  }
  // observables and contacts() evaluate the state at the end of the step
  packKinematics();
  return {};
}

std::string System::stepThreaded(std::int64_t n) {
#if defined(_OPENMP)
  // One parallel region for all n steps; each thread owns a fixed block of disks (and
  // so of list rows and wall pairs). Per step: predict + pack own disks | barrier |
  // (walls, thread 0) | barrier | (rebuild, one thread) | pair slots of own rows | barrier |
  // sums of own disks (the serial order, so the bits of one thread), correct own disks.
  const int nt = omp_get_max_threads();
  std::vector<Real> disp(nt, 0), overlapSeen(nt, 0);
  std::string err;
  const std::int64_t base = m_step;
  std::int64_t done = 0;
  const Real dt = m_p.dt;
  const bool wet = m_p.bridge.enabled;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num(), T = omp_get_num_threads();
    const int b = static_cast<int>(static_cast<long>(m_N) * t / T);
    const int e = static_cast<int>(static_cast<long>(m_N) * (t + 1) / T);
    Real maxOverlap = 0;
    std::uint8_t dense = 1;  // SIMD kernel or one pair at a time, by the touching share
    for (std::int64_t s = 0; s < n; ++s) {
      const Real tNext = (base + s + 1) * dt;
      predictRange(b, e);
      disp[t] = m_listValid ? maxDisplacement2(b, e) : Real(0);  // own disks
      // Every thread finished last step's wall forces before the last barrier, and reads
      // this step's walls through a view taken after the next one.
      if (t == 0) placeWalls(tNext);
#pragma omp barrier
      const WallView walls = wallView();
      // every thread reaches the same decision from the same numbers
      bool rebuild = !m_listValid;
      if (!rebuild) {
        Real maxI = 0;
        for (int u = 0; u < T; ++u) maxI = std::max(maxI, disp[u]);
        rebuild = needsRebuild(std::sqrt(maxI));
      }
      if (rebuild) {
#pragma omp single
        rebuildNeighbors();
      }
      wet ? pairSlots<true>(b, e, true, maxOverlap, dense)
          : pairSlots<false>(b, e, true, maxOverlap, dense);
#pragma omp barrier
      wet ? gatherRows<true>(b, e, walls, true, maxOverlap)
          : gatherRows<false>(b, e, walls, true, maxOverlap);
      correctRange(b, e);
      overlapSeen[t] = maxOverlap;
      if (((base + s + 1) % kHealthEvery) == 0 || s + 1 == n) {
#pragma omp barrier
#pragma omp single
        {
          m_step = base + s + 1;
          done = s + 1;
          for (int u = 0; u < T; ++u) m_maxOverlapSeen = std::max(m_maxOverlapSeen, overlapSeen[u]);
          err = health();
        }
        if (!err.empty()) break;
      }
    }
  }
  m_step = base + done;
  packKinematics();
  return err;
#else
  return step(n);
#endif
}

std::string System::health() const {
  for (int i = 0; i < m_N; ++i) {
    if (!std::isfinite(m_x[i]) || !std::isfinite(m_y[i]) || !std::isfinite(m_vx[i]) ||
        !std::isfinite(m_vy[i]) || !std::isfinite(m_w[i]))
      return "non-finite position or velocity of disk " + std::to_string(i) + " at step " +
             std::to_string(m_step);
  }
  if (m_maxOverlapSeen > m_p.maxOverlap)
    return "an overlap of " + std::to_string(m_maxOverlapSeen) + " d exceeds the limit of " +
           std::to_string(m_p.maxOverlap) + " d (step " + std::to_string(m_step) + ")";
  if (m_p.walls.enabled) {
    const Real half = Real(0.5) * side();
    for (int i = 0; i < m_N; ++i)
      if (std::fabs(m_x[i] - m_p.walls.cx) > half || std::fabs(m_y[i] - m_p.walls.cy) > half)
        return "disk " + std::to_string(i) + " escaped the walls at step " +
               std::to_string(m_step);
  }
  return {};
}

// ---------------------------------------------------------------- state

SystemState System::state() const {
  SystemState s;
  s.step = m_step;
  s.x = m_x; s.y = m_y; s.th = m_th; s.vx = m_vx; s.vy = m_vy; s.w = m_w;
  if (usesGear()) {
    s.gear.resize(12 * static_cast<size_t>(m_N));
    for (int g = 0; g < 12; ++g)  // checkpoint layout: 12 blocks of N
      for (int i = 0; i < m_N; ++i) s.gear[static_cast<size_t>(g) * m_N + i] = m_gear[g * m_N + i];
  } else {
    s.force = m_fx;
    s.force.insert(s.force.end(), m_fy.begin(), m_fy.end());
    s.force.insert(s.force.end(), m_tq.begin(), m_tq.end());
  }
  s.wallL0 = m_p.walls.L0;
  s.wallT0 = m_p.walls.t0;
  s.wallVc = m_p.walls.vc;
  s.wallX0 = m_wx0;
  s.wallY0 = m_wy0;
  auto put = [&](int i, int j, int wall, const ContactHistory& h) {
    // The SIMD path keeps springs, not flags: a pair's history is its spring (zero when
    // not touching) and its bridge; kTouching is rebuilt from the spring, never stored
    // stale, so the exported state is the same whichever path ran.
    const bool spring = h.xi.x != 0 || h.xi.y != 0;
    const std::uint8_t flags = (h.flags & kBridge) | (spring ? kTouching : 0);
    if (!flags) return;
    s.histI.push_back(i);
    s.histJ.push_back(j);
    s.histWall.push_back(wall);
    s.histXi.push_back(h.xi.x);
    s.histXi.push_back(h.xi.y);
    s.histFlags.push_back(flags);
  };
  if (!m_rowStart.empty())
    for (int i = 0; i < m_N; ++i) {
      for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) put(i, m_nbr[k], 0, m_hist[k]);
      for (int k = m_wRowStart[i]; k < m_wRowStart[i + 1]; ++k) put(i, m_wNbr[k], 1, m_wHist[k]);
    }
  return s;
}

void System::setState(const SystemState& s) {
  const size_t N = m_N;
  if (s.x.size() != N || s.y.size() != N || s.th.size() != N || s.vx.size() != N ||
      s.vy.size() != N || s.w.size() != N)
    throw std::invalid_argument("state arrays do not match the number of disks");
  m_step = s.step;
  m_x = s.x; m_y = s.y; m_th = s.th; m_vx = s.vx; m_vy = s.vy; m_w = s.w;
  if (usesGear()) {
    if (s.gear.size() != 12 * N) throw std::invalid_argument("state lacks the Gear arrays");
    for (int g = 0; g < 12; ++g)
      for (size_t i = 0; i < N; ++i) m_gear[g * N + i] = s.gear[g * N + i];
    if (m_p.integrator == Integrator::Gear4)  // the 4-value scheme keeps r4 = 0
      for (int c = 0; c < 3; ++c) std::fill_n(m_gear.begin() + (4 * c + 3) * N, N, Real(0));
  } else {
    if (s.force.size() != 3 * N) throw std::invalid_argument("state lacks the Verlet forces");
    m_fx.assign(s.force.begin(), s.force.begin() + N);
    m_fy.assign(s.force.begin() + N, s.force.begin() + 2 * N);
    m_tq.assign(s.force.begin() + 2 * N, s.force.end());
  }
  if (m_p.walls.enabled) {
    if (s.wallX0.size() != m_wx0.size() || s.wallY0.size() != m_wy0.size())
      throw std::invalid_argument("state holds another wall geometry");
    m_p.walls.L0 = s.wallL0;
    m_p.walls.t0 = s.wallT0;
    m_p.walls.vc = s.wallVc;
    m_wx0 = s.wallX0;
    m_wy0 = s.wallY0;
  }
  placeWalls(time());
  packKinematics();
  m_listValid = false;
  m_rowStart.clear();  // no history to carry: it comes from the state below
  rebuildNeighbors();
  for (size_t e = 0; e < s.histI.size(); ++e) {
    const int i = s.histI[e], j = s.histJ[e];
    const ContactHistory h{{s.histXi[2 * e], s.histXi[2 * e + 1]}, s.histFlags[e]};
    const bool wall = s.histWall[e] != 0;
    const auto& start = wall ? m_wRowStart : m_rowStart;
    const auto& nbr = wall ? m_wNbr : m_nbr;
    auto b = nbr.begin() + start[i], en = nbr.begin() + start[i + 1];
    auto it = std::lower_bound(b, en, j);
    if (it == en || *it != j)
      throw std::invalid_argument("state holds a contact that is not within the skin");
    (wall ? m_wHist : m_hist)[it - nbr.begin()] = h;
  }
}

}  // namespace forcechain
