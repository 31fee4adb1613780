#include "NeighborList.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "Multiversion.h"

namespace forcechain {

namespace {
/// The history of (i, j) in sorted rows, or a zero one.
ContactHistory carried(const Column<int>& start, const Column<int>& nbr,
                       const HistoryColumns& hist, int i, int j) {
  if (start.empty()) return ContactHistory{{0, 0}, 0};
  auto b = nbr.begin() + start[i], e = nbr.begin() + start[i + 1];
  auto it = std::lower_bound(b, e, j);
  if (it != e && *it == j) return hist[it - nbr.begin()];
  return ContactHistory{{0, 0}, 0};
}
}  // namespace

void NeighborList::clear() {
  rowStart.clear();
  nbr.clear();
  hist.clear();
  wRowStart.clear();
  wNbr.clear();
  wHist.clear();
  m_valid = false;
}

void NeighborList::rebuild(const DiskView& D, const Walls& walls, Real skin) {
  const int N = D.n;
  Real dmax = 0;
  for (int i = 0; i < N; ++i) dmax = std::max(dmax, 2 * D.radius[i]);
  Real xmin = std::numeric_limits<Real>::max(), ymin = xmin;
  Real xmax = -xmin, ymax = -xmin;
  auto extend = [&](Real px, Real py) {
    xmin = std::min(xmin, px);
    xmax = std::max(xmax, px);
    ymin = std::min(ymin, py);
    ymax = std::max(ymax, py);
  };
  Column<Real> px(D.x, D.x + N), py(D.y, D.y + N);
  for (int i = 0; i < N; ++i) extend(px[i], py[i]);
  const int nw = walls.count();
  const Real* wx = walls.x().data();
  const Real* wy = walls.y().data();
  for (int k = 0; k < nw; ++k) extend(wx[k], wy[k]);
  if (N == 0) return;
  const Real cell = std::max(dmax, 2 * kWallRadius) + skin;
  m_cells.build(px.data(), py.data(), N, xmin, ymin, xmax, ymax, cell);
  if (nw) m_wallCells.build(wx, wy, nw, xmin, ymin, xmax, ymax, cell);

  // The old history, looked up by (i, j) while the new rows are filled.
  const Column<int> oldStart = std::move(rowStart), oldNbr = std::move(nbr);
  const HistoryColumns oldHist = std::move(hist);
  const Column<int> oldWStart = std::move(wRowStart), oldWNbr = std::move(wNbr);
  const HistoryColumns oldWHist = std::move(wHist);

  rowStart.assign(N + 1, 0);
  wRowStart.assign(N + 1, 0);
  nbr.clear();
  wNbr.clear();
  hist.clear();
  wHist.clear();
  pairMbar.clear();
  pairRadI.clear();
  pairRadJ.clear();
  wMbar.clear();
  wPairI.clear();
  std::vector<int> row;
  m_touchingAtBuild = 0;
  for (int i = 0; i < N; ++i) {
    row.clear();
    const Real xi = px[i], yi = py[i], ri = D.radius[i];
    m_cells.forEachNear(xi, yi, [&](int j) {
      if (j <= i) return;
      const Real dx = xi - px[j], dy = yi - py[j], rs = ri + D.radius[j], rc = rs + skin;
      const Real r2 = dx * dx + dy * dy;
      if (r2 < rc * rc) row.push_back(j);
      m_touchingAtBuild += r2 < rs * rs;
    });
    std::sort(row.begin(), row.end());
    for (int j : row) {
      nbr.push_back(j);
      pairMbar.push_back(D.mass[i] * D.mass[j] / (D.mass[i] + D.mass[j]));
      pairRadI.push_back(ri);
      pairRadJ.push_back(D.radius[j]);
      hist.push_back(carried(oldStart, oldNbr, oldHist, i, j));
    }
    rowStart[i + 1] = static_cast<int>(nbr.size());
    if (nw) {
      row.clear();
      const Real rc = ri + kWallRadius + skin;
      m_wallCells.forEachNear(xi, yi, [&](int k) {
        const Real dx = xi - wx[k], dy = yi - wy[k];
        if (dx * dx + dy * dy < rc * rc) row.push_back(k);
      });
      std::sort(row.begin(), row.end());
      for (int k : row) {
        wNbr.push_back(k);
        wPairI.push_back(i);
        wMbar.push_back(1 / (D.inverseMass[i] + walls.inverseMass()));
        wHist.push_back(carried(oldWStart, oldWNbr, oldWHist, i, k));
      }
    }
    wRowStart[i + 1] = static_cast<int>(wNbr.size());
  }
  // each disk's terms (its force sum's order): the slots (i, j), i < j, that end on it
  // as j, in increasing slot order (index P + k: the force on j), then its own row
  const size_t P = nbr.size();
  termStart.assign(N + 1, 0);
  for (size_t k = 0; k < P; ++k) ++termStart[nbr[k] + 1];
  for (int i = 0; i < N; ++i) termStart[i + 1] += termStart[i] + rowStart[i + 1] - rowStart[i];
  term.resize(2 * P);
  std::vector<int> fill(termStart.begin(), termStart.end() - 1);
  for (size_t k = 0; k < P; ++k) term[fill[nbr[k]]++] = static_cast<int>(P + k);
  for (int i = 0; i < N; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) term[fill[i]++] = k;
  pairI.resize(P);
  for (int i = 0; i < N; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) pairI[k] = i;
  // the grouped, transposed terms (walls at 2P + k, padding at the zero entry 2P + W)
  const int groups = (N + kGroup - 1) / kGroup;
  const int zero = static_cast<int>(2 * P + wNbr.size());
  auto sumLength = [&](int i) {
    return termStart[i + 1] - termStart[i] + wRowStart[i + 1] - wRowStart[i];
  };
  groupStart.assign(groups + 1, 0);
  for (int g = 0; g < groups; ++g) {
    int longest = 0;
    for (int i = g * kGroup; i < std::min(N, (g + 1) * kGroup); ++i)
      longest = std::max(longest, sumLength(i));
    groupStart[g + 1] = groupStart[g] + kGroup * longest;
  }
  groupTerm.assign(groupStart[groups], zero);
  for (int i = 0; i < N; ++i) {
    int* lane = groupTerm.data() + groupStart[i / kGroup] + i % kGroup;
    int t = 0;
    for (int u = termStart[i]; u < termStart[i + 1]; ++u) lane[kGroup * t++] = term[u];
    for (int k = wRowStart[i]; k < wRowStart[i + 1]; ++k)
      lane[kGroup * t++] = static_cast<int>(2 * P) + k;
  }
  ringBuffers = 0;  // until ensureRing
  m_ringBuilt = false;
  m_refX = std::move(px);
  m_refY = std::move(py);
  m_wRefX.assign(walls.x().begin(), walls.x().end());
  m_wRefY.assign(walls.y().begin(), walls.y().end());
  m_valid = true;
  ++m_rebuilds;
}

void NeighborList::buildRing() {
  const int N = rows(), B = kBlockRows;
  const long P = static_cast<long>(nbr.size());
  const int blocks = (N + B - 1) / B;
  int S = 0, reach = 0;  // slots of the largest block; blocks back to a disk's oldest term
  for (int b = 0; b < blocks; ++b)
    S = std::max(S, rowStart[std::min(N, (b + 1) * B)] - rowStart[b * B]);
  for (int i = 0; i < N; ++i)
    for (int t = termStart[i]; t < termStart[i + 1]; ++t)
      if (term[t] >= P) reach = std::max(reach, i / B - pairI[term[t] - P] / B);
  ringBuffers = reach < kMaxRingBuffers ? reach + 1 : 0;
  ringSlots = S;
  ringTerm.clear();
  ringGroupTerm.clear();
  if (!ringBuffers) return;
  const long RS = long(ringBuffers) * S;
  auto toRing = [&](int q) {
    if (q >= 2 * P) return static_cast<int>(2 * RS + (q - 2 * P));  // walls, the zero
    const bool jSide = q >= P;
    const int k = jSide ? q - static_cast<int>(P) : q, b = pairI[k] / B;
    return static_cast<int>((jSide ? RS : 0) + ringEntry(b) + (k - rowStart[b * B]));
  };
  ringTerm.resize(term.size());
  for (size_t t = 0; t < term.size(); ++t) ringTerm[t] = toRing(term[t]);
  ringGroupTerm.resize(groupTerm.size());
  for (size_t t = 0; t < groupTerm.size(); ++t) ringGroupTerm[t] = toRing(groupTerm[t]);
}

NeighborList::SlotBlocks NeighborList::spreadInto(NeighborList& out, const Blocks& disks) const {
  out.m_valid = m_valid;
  out.m_rebuilds = m_rebuilds;
  out.m_touchingAtBuild = m_touchingAtBuild;
  out.ringBuffers = 0;
  out.m_ringBuilt = true;  // the threaded step sums in the global layout
  if (!m_valid) return {};
  const Blocks slots = disks.ranges(rowStart, Blocks::kGap, kGroup);
  const Blocks walls = disks.ranges(wRowStart, Blocks::kGap, kGroup);
  const long P = static_cast<long>(nbr.size()), Ps = slots.storage;
  // groups of kGroup disks: blocks of disks start on multiples of kGroup, in storage too
  Blocks groups;
  for (long i : disks.first) groups.first.push_back((i + kGroup - 1) / kGroup);
  for (long s : disks.at) groups.at.push_back(s / kGroup);
  groups.storage = disks.storage / kGroup;
  const Blocks terms = disks.ranges(termStart, Blocks::kGap, kGroup);
  const Blocks groupTerms = groups.ranges(groupStart, Blocks::kGap, kGroup);

  disks.spreadStarts(rowStart, slots, out.rowStart);
  disks.spreadStarts(termStart, terms, out.termStart);
  groups.spreadStarts(groupStart, groupTerms, out.groupStart);
  disks.spreadStarts(wRowStart, walls, out.wRowStart);
  auto toDisk = [&](const Column<int>& in, const Blocks& b, Column<int>& o) {
    b.spread(in, o);
    for (int t = 0; t < b.count(); ++t)
      for (long k = b.at[t]; k < b.end(t); ++k) o[k] = static_cast<int>(disks(o[k]));
  };
  toDisk(nbr, slots, out.nbr);
  toDisk(pairI, slots, out.pairI);
  toDisk(wPairI, walls, out.wPairI);
  slots.spread(pairMbar, out.pairMbar);
  slots.spread(pairRadI, out.pairRadI);
  slots.spread(pairRadJ, out.pairRadJ);
  slots.spread(hist.xiX, out.hist.xiX);
  slots.spread(hist.xiY, out.hist.xiY);
  slots.spread(hist.flags, out.hist.flags);
  walls.spread(wNbr, out.wNbr);
  walls.spread(wMbar, out.wMbar);
  walls.spread(wHist.xiX, out.wHist.xiX);
  walls.spread(wHist.xiY, out.wHist.xiY);
  walls.spread(wHist.flags, out.wHist.flags);
  // a sum's term: slot k's result on i (k), on j (P + k), wall slot k's (2P + k), or the
  // zero (2P + W), in the spread results (the zero after the spread wall slots)
  const long W = static_cast<long>(wNbr.size());
  auto toResult = [&](const Column<int>& in, const Blocks& b, Column<int>& o) {
    o.resize(b.storage);
    for (int t = 0; t < b.count(); ++t)
      for (long u = b.first[t]; u < b.first[t + 1]; ++u) {
        const long q = in[u];
        o[u - b.first[t] + b.at[t]] = static_cast<int>(
            q < P       ? slots(q)
            : q < 2 * P ? Ps + slots(q - P)
            : q < 2 * P + W ? 2 * Ps + walls(q - 2 * P)
                            : 2 * Ps + walls.storage);
      }
  };
  toResult(term, terms, out.term);
  toResult(groupTerm, groupTerms, out.groupTerm);
  disks.spread(m_refX, out.m_refX);
  disks.spread(m_refY, out.m_refY);
  out.m_wRefX = m_wRefX;
  out.m_wRefY = m_wRefY;
  return {slots, walls};
}

void NeighborList::collectHistory(const NeighborList& spread, const SlotBlocks& blocks) {
  if (!m_valid) return;
  blocks.slots.collect(spread.hist.xiX, hist.xiX);
  blocks.slots.collect(spread.hist.xiY, hist.xiY);
  blocks.slots.collect(spread.hist.flags, hist.flags);
  blocks.walls.collect(spread.wHist.xiX, wHist.xiX);
  blocks.walls.collect(spread.wHist.xiY, wHist.xiY);
  blocks.walls.collect(spread.wHist.flags, wHist.flags);
}

FC_MULTIVERSION(Real, maxSquaredDisplacement,
                (int b, int e, const Real* x, const Real* y, const Real* refX, const Real* refY),
                (b, e, x, y, refX, refY))

Real NeighborList::maxDisplacement2(const Real* x, const Real* y, int b, int e) const {
  return maxSquaredDisplacement(b, e, x, y, m_refX.data(), m_refY.data());
}

Real NeighborList::maxWallDisplacement(const Walls& walls) const {
  // the disks' vectorised pass (a scalar max is one long dependent chain)
  return std::sqrt(maxSquaredDisplacement(0, walls.count(), walls.x().data(), walls.y().data(),
                                          m_wRefX.data(), m_wRefY.data()));
}

long NeighborList::slotOf(int i, int j, bool wall) const {
  const auto& start = wall ? wRowStart : rowStart;
  const auto& row = wall ? wNbr : nbr;
  if (start.empty()) return -1;
  auto b = row.begin() + start[i], e = row.begin() + start[i + 1];
  auto it = std::lower_bound(b, e, j);
  if (it == e || *it != j) return -1;
  return it - row.begin();
}

}  // namespace forcechain
