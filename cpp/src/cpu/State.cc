/// Checkpoint state of the CPU driver: export, restore, and moving disks in place.
#include <stdexcept>

#include "System.h"

namespace forcechain {

SystemState System::state() const {
  const Disks& D = m_disks;
  SystemState s;
  s.step = m_step;
  auto copy = [](auto& to, const auto& from) { to.assign(from.begin(), from.end()); };
  copy(s.x, D.x); copy(s.y, D.y); copy(s.th, D.th);
  copy(s.vx, D.vx); copy(s.vy, D.vy); copy(s.w, D.w);
  m_integrator.save(D, s);
  const WallParams& W = m_walls.params();
  s.wallL0 = W.L0;
  s.wallT0 = W.t0;
  s.wallVc = W.vc;
  s.wallX0 = m_walls.x0();
  s.wallY0 = m_walls.y0();
  auto put = [&](int i, int j, int wall, const ContactHistory& h) {
    // A pair's history is its spring (zero when not touching) and its bridge; kTouching
    // is rebuilt from the spring, never stored stale, so the exported state is the same
    // whichever pair loop ran.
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
  const NeighborList& L = m_list;
  if (!L.rowStart.empty())
    for (int i = 0; i < size(); ++i) {
      for (int k = L.rowStart[i]; k < L.rowStart[i + 1]; ++k) put(i, L.nbr[k], 0, L.hist[k]);
      for (int k = L.wRowStart[i]; k < L.wRowStart[i + 1]; ++k) put(i, L.wNbr[k], 1, L.wHist[k]);
    }
  return s;
}

void System::setState(const SystemState& s) {
  const size_t N = size();
  if (s.x.size() != N || s.y.size() != N || s.th.size() != N || s.vx.size() != N ||
      s.vy.size() != N || s.w.size() != N)
    throw std::invalid_argument("state arrays do not match the number of disks");
  Disks& D = m_disks;
  m_step = s.step;
  auto copy = [](auto& to, const auto& from) { to.assign(from.begin(), from.end()); };
  copy(D.x, s.x); copy(D.y, s.y); copy(D.th, s.th);
  copy(D.vx, s.vx); copy(D.vy, s.vy); copy(D.w, s.w);
  m_walls.setSegment(s.wallL0, s.wallT0, s.wallVc, s.wallX0, s.wallY0);
  m_walls.placeAt(time());
  D.evaluateAtState();
  m_list.clear();  // no history to carry: it comes from the state below
  rebuildNeighbors();
  for (size_t e = 0; e < s.histI.size(); ++e) {
    const bool wall = s.histWall[e] != 0;
    const long k = m_list.slotOf(s.histI[e], s.histJ[e], wall);
    if (k < 0) throw std::invalid_argument("state holds a contact that is not within the skin");
    (wall ? m_list.wHist : m_list.hist)
        .set(k, ContactHistory{{s.histXi[2 * e], s.histXi[2 * e + 1]}, s.histFlags[e]});
  }
  if (!m_integrator.load(s, D)) {
    // another integrator's state (or none): start this one as at the start of a run
    computeForces(false);
    m_integrator.start(D);
  }
}

void System::moveDisks(const std::vector<Real>& x, const std::vector<Real>& y,
                       const std::vector<Real>& vx, const std::vector<Real>& vy,
                       const std::vector<Real>& w) {
  const size_t N = size();
  if (x.size() != N || y.size() != N || vx.size() != N || vy.size() != N || w.size() != N)
    throw std::invalid_argument("arrays do not match the number of disks");
  SystemState s = state();
  const bool velocitiesChanged = vx != s.vx || vy != s.vy || w != s.w;
  s.x = x; s.y = y; s.vx = vx; s.vy = vy; s.w = w;
  setState(s);
  if (velocitiesChanged) m_integrator.velocitiesChanged(m_disks);  // Gear: r1 = v dt
}

}  // namespace forcechain
