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
  const Real* __restrict kin = &a.kin[0].x;  // 6 per disk (Kin): plain indexing vectorises best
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
    const int oi = 6 * I[k], oj = 6 * J[k];  // indexed loads: gathers for the vectoriser
    const Body bi{{kin[oi], kin[oi + 1]}, {kin[oi + 2], kin[oi + 3]}, kin[oi + 4], kin[oi + 5]};
    const Body bj{{kin[oj], kin[oj + 1]}, {kin[oj + 2], kin[oj + 3]}, kin[oj + 4], kin[oj + 5]};
    ContactResult c;
    evaluateSlot<false>(cp, bp, bi, bj, mbar[k], dt, Advance, hist[k], c);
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

}  // namespace forcechain
