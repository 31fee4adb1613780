#include "PairKernel.h"

#include <algorithm>

#include "Multiversion.h"

namespace forcechain {

namespace {

FC_INLINE Body bodyOf(const Kin& k) { return Body{{k.x, k.y}, {k.vx, k.vy}, k.w, k.rad}; }

struct SlotPointers {
  const Kin* kin;
  const int* i;
  const int* j;
  const Real* mbar;
  ContactHistory* hist;
  Real *fx, *fy, *ti, *tj, *overlap;
};

template <bool Advance>
FC_INLINE Real slotsBody(const PairLaw& law, int kb, int ke, const SlotPointers& a) {
  const Kin* __restrict kin = a.kin;
  const int* __restrict I = a.i;
  const int* __restrict J = a.j;
  const Real* __restrict mbar = a.mbar;
  ContactHistory* __restrict hist = a.hist;
  Real* __restrict fx = a.fx;
  Real* __restrict fy = a.fy;
  Real* __restrict ti = a.ti;
  Real* __restrict tj = a.tj;
  Real* __restrict overlap = a.overlap;
  const ContactParams cp = law.contact;
  const BridgeParams bp{};  // dry
  const Real dt = law.dt;
#pragma GCC ivdep  // the arrays never overlap (GCC ignores restrict on locals)
  for (int k = kb; k < ke; ++k) {
    ContactResult c;  // indexed loads of kin: gathers for the vectoriser
    evaluateSlot<false>(cp, bp, bodyOf(kin[I[k]]), bodyOf(kin[J[k]]), mbar[k], dt, Advance,
                        hist[k], c);
    fx[k] = c.forceI.x;
    fy[k] = c.forceI.y;
    ti[k] = c.torqueI;
    tj[k] = c.torqueJ;
    overlap[k] = c.overlap;
  }
  Real maxOverlap = 0;  // apart: a max reduction of doubles would block the vectoriser
  for (int k = kb; k < ke; ++k) maxOverlap = std::max(maxOverlap, overlap[k]);
  return maxOverlap;
}

FC_INLINE Real slotsAdvanceBody(const PairLaw& law, int kb, int ke, const SlotPointers& a) {
  return slotsBody<true>(law, kb, ke, a);
}
FC_INLINE Real slotsEvaluateBody(const PairLaw& law, int kb, int ke, const SlotPointers& a) {
  return slotsBody<false>(law, kb, ke, a);
}
FC_MULTIVERSION(Real, slotsAdvance, (const PairLaw& law, int kb, int ke, const SlotPointers& a),
                (law, kb, ke, a))
FC_MULTIVERSION(Real, slotsEvaluate, (const PairLaw& law, int kb, int ke, const SlotPointers& a),
                (law, kb, ke, a))

}  // namespace

void SlotResults::resize(size_t P) {
  fx.assign(P, 0);
  fy.assign(P, 0);
  ti.assign(P, 0);
  tj.assign(P, 0);
  overlap.assign(P, 0);
}

Real evaluateSlots(const PairLaw& law, bool advance, int kb, int ke, const Kin* kin,
                   NeighborList& list, SlotResults& out) {
  const SlotPointers a{kin,           list.pairI.data(), list.nbr.data(), list.pairMbar.data(),
                       list.hist.data(), out.fx.data(),  out.fy.data(),   out.ti.data(),
                       out.tj.data(),  out.overlap.data()};
  return advance ? slotsAdvance(law, kb, ke, a) : slotsEvaluate(law, kb, ke, a);
}

template <bool Wet>
void wallPairs(const PairLaw& law, bool advance, int i, const Kin* kin, const WallView& walls,
               NeighborList& list, Real& fx, Real& fy, Real& tq, Real& maxOverlap) {
  const Body bi = bodyOf(kin[i]);
  for (int k = list.wRowStart[i]; k < list.wRowStart[i + 1]; ++k) {
    const int w = list.wNbr[k];
    const Body bw{{walls.x[w], walls.y[w]}, {walls.vx[w], walls.vy[w]}, 0, kWallRadius};
    ContactHistory& h = list.wHist[k];
    ContactHistory hl = h;
    ContactResult c;
    if (evaluateSlot<Wet>(law.contact, law.bridge, bi, bw, list.wMbar[k], law.dt, advance, hl,
                          c)) {
      fx += c.forceI.x;
      fy += c.forceI.y;
      tq += c.torqueI;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
    if (advance) h = hl;
  }
}

template <bool Wet>
int scalarSlots(const PairLaw& law, bool advance, int b, int e, const Kin* kin,
                NeighborList& list, SlotResults& out, Real& maxOverlap) {
  int acting = 0;
  for (int i = b; i < e; ++i) {
    const Body bi = bodyOf(kin[i]);
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const Kin& kj = kin[list.nbr[k]];
      const Real dx = bi.r.x - kj.x, dy = bi.r.y - kj.y;
      ContactHistory& h = list.hist[k];
      if (!pairMayAct<Wet>(dx * dx + dy * dy, bi.radius + kj.rad, h)) {
        releaseSlot(h, advance);
        out.fx[k] = out.fy[k] = out.ti[k] = out.tj[k] = 0;
        continue;
      }
      ++acting;
      ContactHistory hl = h;
      ContactResult c;
      const bool acts = evaluateSlot<Wet>(law.contact, law.bridge, bi, bodyOf(kj),
                                          list.pairMbar[k], law.dt, advance, hl, c);
      if (advance) h = hl;
      out.fx[k] = acts ? c.forceI.x : 0;
      out.fy[k] = acts ? c.forceI.y : 0;
      out.ti[k] = acts ? c.torqueI : 0;
      out.tj[k] = acts ? c.torqueJ : 0;
      if (acts) maxOverlap = std::max(maxOverlap, c.overlap);
    }
  }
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
    const Body bi = bodyOf(kin[i]);
    Real fx = Fx[i], fy = Fy[i], tq = Tq[i];  // pairs (k, i), k < i, are already in
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const int j = list.nbr[k];
      const Kin& kj = kin[j];
      const Real dx = bi.r.x - kj.x, dy = bi.r.y - kj.y;
      ContactHistory& h = list.hist[k];
      if (!pairMayAct<Wet>(dx * dx + dy * dy, bi.radius + kj.rad, h)) {  // the common case
        releaseSlot(h, advance);
        continue;
      }
      ++acting;
      ContactHistory hl = h;
      ContactResult c;
      const bool acts = evaluateSlot<Wet>(law.contact, law.bridge, bi, bodyOf(kj),
                                          list.pairMbar[k], law.dt, advance, hl, c);
      if (advance) h = hl;
      if (!acts) continue;  // a bridge that ruptured this step
      fx += c.forceI.x;
      fy += c.forceI.y;
      tq += c.torqueI;
      Fx[j] -= c.forceI.x;
      Fy[j] -= c.forceI.y;
      Tq[j] += c.torqueJ;
      maxOverlap = std::max(maxOverlap, c.overlap);
    }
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
  for (int i = b; i < e; ++i) {
    Real fx = 0, fy = 0, tq = 0;
    for (int r = list.revStart[i]; r < list.revStart[i + 1]; ++r) {
      const int k = list.revPair[r];
      fx -= s.fx[k];
      fy -= s.fy[k];
      tq += s.tj[k];
    }
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      fx += s.fx[k];
      fy += s.fy[k];
      tq += s.ti[k];
    }
    if (list.wRowStart[i] != list.wRowStart[i + 1])
      wallPairs<Wet>(law, advance, i, D.kin.data(), walls, list, fx, fy, tq, maxOverlap);
    D.fx[i] = fx;
    D.fy[i] = fy;
    D.tq[i] = tq;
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
