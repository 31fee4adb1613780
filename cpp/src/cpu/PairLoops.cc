/// The scalar pair loops of the CPU driver (PairKernel.h): wall pairs, rows one pair at a
/// time, and the per-disk gather of the slot results. Compiled without the SIMD kernel's
/// -fno-trapping-math: GCC then leaves these loops scalar, which measured faster.
#include <algorithm>

#include "PairKernel.h"

namespace forcechain {

namespace {
FC_INLINE Body bodyOf(const Kin& k) { return Body{{k.x, k.y}, {k.vx, k.vy}, k.w, k.rad}; }
}  // namespace

template <bool Wet>
void wallPairs(const PairLaw& law, bool advance, int i, const Kin* kin, const WallView& walls,
               NeighborList& list, Real& fx, Real& fy, Real& tq, Real& maxOverlap) {
  const Body bi = bodyOf(kin[i]);
  for (int k = list.wRowStart[i]; k < list.wRowStart[i + 1]; ++k) {
    const int w = list.wNbr[k];
    ContactHistory hl = list.wHist[k];
    const Real dx = bi.r.x - walls.x[w], dy = bi.r.y - walls.y[w];
    if (!pairMayAct<Wet>(dx * dx + dy * dy, bi.radius + kWallRadius, hl)) {  // most wall pairs
      if (releaseSlot(hl, advance)) list.wHist.set(k, hl);
      continue;
    }
    const Body bw{{walls.x[w], walls.y[w]}, {walls.vx[w], walls.vy[w]}, 0, kWallRadius};
    ContactResult c;
    if (evaluateSlot<Wet>(law.contact, law.bridge, bi, bw, list.wMbar[k], law.dt, advance, hl,
                          c)) {
      fx += c.forceI.x;
      fy += c.forceI.y;
      tq += c.torqueI;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
    if (advance) list.wHist.set(k, hl);
  }
}

namespace {
/// The scalar pair loop of row i, the one both scalar paths run: pairs that cannot act
/// are screened out (pairMayAct) and keep no history (releaseSlot); the others go
/// through evaluateSlot. onPair(k, j, c) sees each pair that acts, onIdle(k) the others.
/// Returns the pairs evaluated (for the dense/dilute choice).
template <bool Wet, class OnPair, class OnIdle>
FC_INLINE int scalarRow(const PairLaw& law, bool advance, int i, const Kin* kin,
                        NeighborList& list, OnPair&& onPair, OnIdle&& onIdle) {
  const Body bi = bodyOf(kin[i]);
  int evaluated = 0;
  for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
    const int j = list.nbr[k];
    const Kin& kj = kin[j];
    const Real dx = bi.r.x - kj.x, dy = bi.r.y - kj.y;
    ContactHistory hl = list.hist[k];
    if (!pairMayAct<Wet>(dx * dx + dy * dy, bi.radius + kj.rad, hl)) {  // the common case
      if (releaseSlot(hl, advance)) list.hist.set(k, hl);
      onIdle(k);
      continue;
    }
    ++evaluated;
    ContactResult c;
    const bool acts = evaluateSlot<Wet>(law.contact, law.bridge, bi, bodyOf(kj),
                                        list.pairMbar[k], law.dt, advance, hl, c);
    if (advance) list.hist.set(k, hl);
    if (acts)
      onPair(k, j, c);
    else
      onIdle(k);  // a bridge that ruptured this step
  }
  return evaluated;
}
}  // namespace

template <bool Wet>
int scalarSlots(const PairLaw& law, bool advance, int b, int e, const Kin* kin,
                NeighborList& list, SlotResults& out, Real& maxOverlap) {
  int acting = 0;
  for (int i = b; i < e; ++i)
    acting += scalarRow<Wet>(
        law, advance, i, kin, list,
        [&](int k, int, const ContactResult& c) {
          out.put(k, c.forceI.x, c.forceI.y, c.torqueI, c.torqueJ);
          maxOverlap = std::max(maxOverlap, c.overlap);
        },
        [&](int k) { out.put(k, 0, 0, 0, 0); });
  return acting;
}

template <bool Wet>
int scalarRows(const PairLaw& law, bool advance, int b, int e, Disks& D, const WallView& walls,
               NeighborList& list, Real& maxOverlap) {
  const Kin* __restrict kin = D.kin.data();
  Real* __restrict Fx = D.fx.data();
  Real* __restrict Fy = D.fy.data();
  Real* __restrict Tq = D.tq.data();
  int acting = 0;
  for (int i = b; i < e; ++i) {
    Real fx = Fx[i], fy = Fy[i], tq = Tq[i];  // pairs (k, i), k < i, are already in
    acting += scalarRow<Wet>(
        law, advance, i, kin, list,
        [&](int, int j, const ContactResult& c) {  // Newton's third law: scatter to j
          fx += c.forceI.x;
          fy += c.forceI.y;
          tq += c.torqueI;
          Fx[j] -= c.forceI.x;
          Fy[j] -= c.forceI.y;
          Tq[j] += c.torqueJ;
          maxOverlap = std::max(maxOverlap, c.overlap);
        },
        [](int) {});
    if (list.wRowStart[i] != list.wRowStart[i + 1])
      wallPairs<Wet>(law, advance, i, kin, walls, list, fx, fy, tq, maxOverlap);
    Fx[i] = fx;
    Fy[i] = fy;
    Tq[i] = tq;
  }
  return acting;
}

template <bool Wet>
void gatherRows(const PairLaw& law, bool advance, int b, int e, Disks& D, const WallView& walls,
                NeighborList& list, const SlotResults& s, Real& maxOverlap) {
  // one loop per disk over its terms (NeighborList::term: the pairs (k, i), k < i, in
  // increasing k, then its own pairs in increasing j), then the walls: the order of the
  // serial scatter, so the same bits. Raw pointers, loaded once: the wall pairs' call
  // would otherwise reload every vector.
  const int* __restrict termStart = list.termStart.data();
  const int* __restrict term = list.term.data();
  const int* __restrict wRowStart = list.wRowStart.data();
  const Real* __restrict sfx = s.fx.data();
  const Real* __restrict sfy = s.fy.data();
  const Real* __restrict st = s.torque.data();
  const Real* __restrict wfx = s.fx.data() + 2 * s.slots;  // the wall slots' results
  const Real* __restrict wfy = s.fy.data() + 2 * s.slots;
  const Real* __restrict wtq = s.torque.data() + 2 * s.slots;
  Real* __restrict Fx = D.fx.data();
  Real* __restrict Fy = D.fy.data();
  Real* __restrict Tq = D.tq.data();
  constexpr int G = NeighborList::kGroup;
  const int g0 = (b + G - 1) / G, g1 = e / G;  // groups within [b, e)
  if (!Wet && g0 < g1) {  // whole groups as vectors; the disks before and after one by one
    gatherGroups(g0, g1, list, s, D);
    gatherRows<false>(law, advance, b, G * g0, D, walls, list, s, maxOverlap);
    if (G * g1 < e) gatherRows<false>(law, advance, G * g1, e, D, walls, list, s, maxOverlap);
    return;
  }
  for (int i = b; i < e; ++i) {
    Real fx = 0, fy = 0, tq = 0;
    for (int t = termStart[i]; t < termStart[i + 1]; ++t) {
      const int m = term[t];
      fx += sfx[m];
      fy += sfy[m];
      tq += st[m];
    }
    if constexpr (Wet) {
      if (wRowStart[i] != wRowStart[i + 1])
        wallPairs<Wet>(law, advance, i, D.kin.data(), walls, list, fx, fy, tq, maxOverlap);
    } else {  // evaluated beside the disk slots (evaluateWallSlots), in wallPairs' order
      for (int k = wRowStart[i]; k < wRowStart[i + 1]; ++k) {
        fx += wfx[k];
        fy += wfy[k];
        tq += wtq[k];
      }
    }
    Fx[i] = fx;
    Fy[i] = fy;
    Tq[i] = tq;
  }
}

template int scalarSlots<false>(const PairLaw&, bool, int, int, const Kin*, NeighborList&,
                                SlotResults&, Real&);
template int scalarSlots<true>(const PairLaw&, bool, int, int, const Kin*, NeighborList&,
                               SlotResults&, Real&);
template int scalarRows<false>(const PairLaw&, bool, int, int, Disks&, const WallView&,
                               NeighborList&, Real&);
template int scalarRows<true>(const PairLaw&, bool, int, int, Disks&, const WallView&,
                              NeighborList&, Real&);
template void gatherRows<false>(const PairLaw&, bool, int, int, Disks&, const WallView&,
                                NeighborList&, const SlotResults&, Real&);
template void gatherRows<true>(const PairLaw&, bool, int, int, Disks&, const WallView&,
                               NeighborList&, const SlotResults&, Real&);

}  // namespace forcechain
