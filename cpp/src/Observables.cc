/// Read-only evaluation of the current state and the per-sample observables (SPEC §8).
#include <algorithm>
#include <cmath>

#include "System.h"
#include "forcechain/analysis/DampingRate.h"
#include "forcechain/analysis/Percolation.h"
#include "forcechain/analysis/Stress.h"

namespace forcechain {

namespace {
constexpr Real kPi = 3.14159265358979323846;
constexpr int kMaxContactNumber = 12;  // histogram bins 0..12 (SPEC §8)
constexpr int kAngleBins = 36;         // contact angles folded to [0, pi) (SPEC §8)
}  // namespace

ContactList System::contacts() {
  maybeRebuild();
  ContactList c;
  const ContactParams& cp = m_p.contact;
  auto push = [&](int i, int j, int wallDisk, const ContactResult& r, const ContactHistory& h,
                  Real rsum, Real mbar) {
    c.mbar.push_back(mbar);
    c.i.push_back(i);
    c.j.push_back(j);
    c.wallDisk.push_back(wallDisk);
    c.fn.push_back(r.fn);
    c.ft.push_back(r.ft);
    c.overlap.push_back(r.overlap);
    c.nx.push_back(r.n.x);
    c.ny.push_back(r.n.y);
    c.fx.push_back(r.forceI.x);
    c.fy.push_back(r.forceI.y);
    c.distance.push_back(rsum - r.overlap);
    // elastic energy of the normal and tangential springs
    const Real xi2 = norm2(h.xi);  // zero unless touching
    c.springEnergy.push_back(Real(0.5) * (cp.kn * r.overlap * r.overlap + cp.kt * xi2));
  };
  for (int i = 0; i < m_N; ++i) {
    const Body bi{{m_x[i], m_y[i]}, {m_vx[i], m_vy[i]}, m_w[i], m_rad[i]};
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) {
      const int j = m_nbr[k];
      const Body bj{{m_x[j], m_y[j]}, {m_vx[j], m_vy[j]}, m_w[j], m_rad[j]};
      ContactHistory h = m_hist[k];
      ContactResult r;
      const bool acts = evaluatePair(cp, m_p.bridge, bi, bj, m_pairMbar[k], m_p.dt, false, h, r);
      if (acts && r.fb > 0) {
        ++c.bridges;
        c.bridgeEnergy += bridgeEnergy(
            m_p.bridge, bridgeRadius(m_p.bridge, bi.radius, bj.radius), -r.overlap);
      }
      if (acts && r.touching) push(i, j, -1, r, h, bi.radius + bj.radius, m_pairMbar[k]);
    }
    for (int k = m_wRowStart[i]; k < m_wRowStart[i + 1]; ++k) {
      const int w = m_wNbr[k];
      const Body bw{{m_wx[w], m_wy[w]}, {m_wvx[w], m_wvy[w]}, 0, kWallRadius};
      ContactHistory h = m_wHist[k];
      ContactResult r;
      const bool acts = evaluatePair(cp, m_p.bridge, bi, bw, m_wMbar[k], m_p.dt, false, h, r);
      if (acts && r.fb > 0) {
        ++c.bridges;
        c.bridgeEnergy += bridgeEnergy(
            m_p.bridge, bridgeRadius(m_p.bridge, bi.radius, bw.radius), -r.overlap);
      }
      if (acts && r.touching) push(i, m_wallId[w], w, r, h, bi.radius + bw.radius, m_wMbar[k]);
    }
  }
  return c;
}

bool System::contactNetworkSpans() {
  maybeRebuild();
  const int N = m_N;
  UnionFind ufx(N + 2), ufy(N + 2);  // virtual nodes N (left / bottom), N + 1 (right / top)
  for (int i = 0; i < N; ++i) {
    const Kin& a = m_kin[i];
    for (int k = m_rowStart[i]; k < m_rowStart[i + 1]; ++k) {
      const Kin& b = m_kin[m_nbr[k]];
      const Real dx = a.x - b.x, dy = a.y - b.y, rs = a.rad + b.rad;
      if (dx * dx + dy * dy < rs * rs) {
        ufx.unite(i, m_nbr[k]);
        ufy.unite(i, m_nbr[k]);
      }
    }
    for (int k = m_wRowStart[i]; k < m_wRowStart[i + 1]; ++k) {
      const int w = m_wNbr[k];
      const Real dx = a.x - m_wx[w], dy = a.y - m_wy[w], rs = a.rad + kWallRadius;
      if (!(dx * dx + dy * dy < rs * rs)) continue;
      switch (m_wallId[w]) {
        case -1: ufx.unite(i, N); break;
        case -2: ufx.unite(i, N + 1); break;
        case -3: ufy.unite(i, N); break;
        default: ufy.unite(i, N + 1); break;
      }
    }
  }
  return ufx.connected(N, N + 1) || ufy.connected(N, N + 1);
}

Real System::kineticEnergyPerDisk() const {
  Real e = 0;
  for (int i = 0; i < m_N; ++i)
    e += Real(0.5) * (m_m[i] * (m_vx[i] * m_vx[i] + m_vy[i] * m_vy[i]) +
                      m_w[i] * m_w[i] / m_invI[i]);
  return m_N ? e / m_N : 0;
}

SampleData System::sample() {
  const ContactList c = contacts();
  const int N = m_N;
  SampleData s{};
  s.nBridges = c.bridges;
  s.Ebridge = c.bridgeEnergy;
  s.step = m_step;
  s.time = time();
  Real Ap = 0;
  for (int i = 0; i < N; ++i) Ap += kPi * m_d[i] * m_d[i] / 4;
  if (m_p.walls.enabled) {
    s.L = side();
    s.area = (s.L - 1) * (s.L - 1);  // inner area, SPEC §3
    s.rhoInner = Ap / s.area;
    s.rhoCenterline = Ap / (s.L * s.L);
    // wall centre lines: c -/+ L/2 for both motions (a rigid wall's ends cross the
    // corners, but its centre line is where the homothetic wall's is)
    const Real h = Real(0.5) * s.L;
    s.wallLeft = m_p.walls.cx - h;
    s.wallRight = m_p.walls.cx + h;
    s.wallBottom = m_p.walls.cy - h;
    s.wallTop = m_p.walls.cy + h;
  } else {
    // no walls: the area is the bounding box of the disks (docs/model.md, "Observables")
    Real xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (int i = 0; i < N; ++i) {
      xmin = std::min(xmin, m_x[i] - m_rad[i]);
      xmax = std::max(xmax, m_x[i] + m_rad[i]);
      ymin = std::min(ymin, m_y[i] - m_rad[i]);
      ymax = std::max(ymax, m_y[i] + m_rad[i]);
    }
    s.area = N ? (xmax - xmin) * (ymax - ymin) : 0;
    s.L = s.rhoCenterline = std::nan("");
    s.rhoInner = Ap / s.area;
    s.wallLeft = s.wallRight = s.wallBottom = s.wallTop = std::nan("");
  }

  std::vector<int> nInterior(N, 0), nAll(N, 0);
  std::vector<std::uint8_t> touch(N, 0);
  std::vector<int> ci, cj;
  s.f.assign(N, 0);
  Real piW[4] = {0, 0, 0, 0};
  StressAccumulator stress;
  s.maxOverlap = 0;
  std::vector<DampingForm> damping;
  damping.reserve(c.size());
  const ContactParams& cp = m_p.contact;
  for (size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    const Real fnAbs = std::fabs(c.fn[k]);
    // lever arms as in the law: d/2 less leverShrink x
    const Real shrink = cp.leverShrink * c.overlap[k];
    const int jj = j >= 0 ? j : i;  // wall pairs: j's entries are unused
    damping.push_back(dampingForm(i, j, c.nx[k], c.ny[k], m_rad[i] - shrink, m_rad[jj] - shrink,
                                  m_m[i], 1 / m_invI[i], m_m[jj], 1 / m_invI[jj], c.mbar[k],
                                  cp.gammaN, cp.gammaT));
    s.f[i] += fnAbs;
    ++nAll[i];
    s.Eel += c.springEnergy[k];
    s.maxOverlap = std::max(s.maxOverlap, c.overlap[k]);
    if (j >= 0) {
      s.f[j] += fnAbs;
      ++nAll[j];
      ++nInterior[i];
      ++nInterior[j];
      ++s.nContacts;
      ci.push_back(i);
      cj.push_back(j);
      stress.add(c.fx[k], c.fy[k], c.nx[k], c.ny[k], c.distance[k]);
      Real phi = std::atan2(c.ny[k], c.nx[k]);
      if (phi < 0) phi += kPi;
      int bin = static_cast<int>(phi / (kPi / kAngleBins));
      s.angleHistogram[std::clamp(bin, 0, kAngleBins - 1)] += 1;
    } else {
      ++s.nWallContacts;
      touch[i] |= static_cast<std::uint8_t>(1u << (-j - 1));  // -1..-4 -> L, R, B, T
      // force on the wall disk is -F_i; its outward wall-normal component, per wall the
      // disk belongs to (corner disks to two walls)
      const std::uint8_t mask = m_wallMask[c.wallDisk[k]];
      if (mask & kLeft) piW[0] += c.fx[k];
      if (mask & kRight) piW[1] -= c.fx[k];
      if (mask & kBottom) piW[2] += c.fy[k];
      if (mask & kTop) piW[3] -= c.fy[k];
    }
  }
  s.Z = N ? 2.0 * s.nContacts / N : 0;
  s.Zw = N ? (2.0 * s.nContacts + s.nWallContacts) / N : 0;
  Real fsum = 0;
  for (int i = 0; i < N; ++i) {
    fsum += s.f[i];
    s.contactNumberHistogram[std::min(nInterior[i], kMaxContactNumber)] += 1;
    if (nAll[i] < 2) ++s.nRattlers;
    s.Ekin += Real(0.5) * m_m[i] * (m_vx[i] * m_vx[i] + m_vy[i] * m_vy[i]);
    s.Erot += Real(0.5) / m_invI[i] * m_w[i] * m_w[i];
  }
  s.fMean = N ? fsum / N : 0;
  s.dampingNumber = m_p.dt * largestDampingRate(damping, N);
  const Thresholds th = percolationThresholds(s.f, ci, cj, touch, s.fMean);
  s.FStarX = th.x;
  s.FStarY = th.y;
  const Real innerLength = m_p.walls.enabled ? s.L - 1 : std::nan("");
  for (int w = 0; w < 4; ++w) s.PiWalls[w] = piW[w] / innerLength;
  s.Pi = 0.25 * (s.PiWalls[0] + s.PiWalls[1] + s.PiWalls[2] + s.PiWalls[3]);
  const StressSummary ss = stress.summary(s.area);
  for (int a = 0; a < 3; ++a) s.stress[a] = ss.sigma[a];
  s.principal[0] = ss.s1;
  s.principal[1] = ss.s2;
  s.tauA = ss.anisotropy;
  s.pressureStress = ss.pressure;
  return s;
}

}  // namespace forcechain
