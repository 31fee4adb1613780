#include "PairKernel.h"

#include <algorithm>
#include <cstdlib>

#include "Multiversion.h"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace forcechain {

namespace {

template <bool Advance>
FC_INLINE Real slotsBody(const ContactParams& p, Real dt, int kb, int ke, const SlotArrays& a) {
  const Real* __restrict kin = a.kin;
  const int* __restrict I = a.i;
  const int* __restrict J = a.j;
  const Real* __restrict mbar = a.mbar;
  ContactHistory* __restrict hist = a.hist;
  Real* __restrict fx = a.fx;
  Real* __restrict fy = a.fy;
  Real* __restrict ti = a.ti;
  Real* __restrict tj = a.tj;
  Real* __restrict overlap = a.overlap;
  const ContactParams law = p;
#pragma GCC ivdep  // the arrays never overlap (GCC ignores restrict on locals)
  for (int k = kb; k < ke; ++k) {
    const int oi = 6 * I[k], oj = 6 * J[k];  // indexed loads: gathers for the vectoriser
    const Vec2 rij{kin[oi] - kin[oj], kin[oi + 1] - kin[oj + 1]};
    const Real r2 = norm2(rij);
    const Real radI = kin[oi + 5], radJ = kin[oj + 5];
    const Real rsum = radI + radJ;
    const bool touching = r2 < rsum * rsum;
    Vec2 xi = hist[k].xi;  // zero unless the pair touched at the last step
    ContactResult c;
    touchingContact(law, rij, r2, rsum, radI, radJ,
                    Vec2{kin[oi + 2] - kin[oj + 2], kin[oi + 3] - kin[oj + 3]}, kin[oi + 4],
                    kin[oj + 4], mbar[k], dt, Advance, xi, c);
    fx[k] = touching ? c.forceI.x : Real(0);
    fy[k] = touching ? c.forceI.y : Real(0);
    ti[k] = touching ? c.torqueI : Real(0);
    tj[k] = touching ? c.torqueJ : Real(0);
    overlap[k] = touching ? c.overlap : Real(0);
    if (Advance) {  // a contact that ends loses its spring
      hist[k].xi.x = touching ? xi.x : Real(0);
      hist[k].xi.y = touching ? xi.y : Real(0);
    }
  }
  Real maxOverlap = 0;  // apart: a max reduction of doubles would block the vectoriser
  for (int k = kb; k < ke; ++k) maxOverlap = std::max(maxOverlap, overlap[k]);
  return maxOverlap;
}

FC_INLINE Real slotsAdvanceBody(const ContactParams& p, Real dt, int kb, int ke,
                                const SlotArrays& a) {
  return slotsBody<true>(p, dt, kb, ke, a);
}
FC_INLINE Real slotsEvaluateBody(const ContactParams& p, Real dt, int kb, int ke,
                                 const SlotArrays& a) {
  return slotsBody<false>(p, dt, kb, ke, a);
}
FC_MULTIVERSION(Real, slotsAdvance,
                (const ContactParams& p, Real dt, int kb, int ke, const SlotArrays& a),
                (p, dt, kb, ke, a))
FC_MULTIVERSION(Real, slotsEvaluate,
                (const ContactParams& p, Real dt, int kb, int ke, const SlotArrays& a),
                (p, dt, kb, ke, a))

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
InstructionSet bestInstructionSet() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return InstructionSet::Avx512;
  if (__builtin_cpu_supports("avx2")) return InstructionSet::Avx2;
  return InstructionSet::Sse2;
}
#else
InstructionSet bestInstructionSet() { return InstructionSet::Sse2; }
#endif

bool parseInstructionSet(const std::string& name, InstructionSet& out) {
  if (name == "sse2" || name == "default") out = InstructionSet::Sse2;
  else if (name == "avx2") out = InstructionSet::Avx2;
  else if (name == "avx512f" || name == "avx512") out = InstructionSet::Avx512;
  else return false;
  return true;
}

/// The best the CPU has, lowered by FORCECHAIN_ISA if set to a supported one.
InstructionSet initialInstructionSet() {
  const InstructionSet best = bestInstructionSet();
  InstructionSet wanted;
  const char* env = std::getenv("FORCECHAIN_ISA");
  if (env && parseInstructionSet(env, wanted) && wanted <= best) return wanted;
  return best;
}

InstructionSet g_active = initialInstructionSet();
}  // namespace

InstructionSet activeInstructionSet() { return g_active; }

const char* instructionSetName(InstructionSet isa) {
  switch (isa) {
    case InstructionSet::Avx512: return "avx512f";
    case InstructionSet::Avx2: return "avx2";
    default: return "sse2";
  }
}

bool setInstructionSet(const std::string& name) {
  InstructionSet wanted;
  if (!parseInstructionSet(name, wanted) || wanted > bestInstructionSet()) return false;
  g_active = wanted;
  return true;
}

std::vector<std::string> supportedInstructionSets() {
  std::vector<std::string> out;
  for (int k = 0; k <= static_cast<int>(bestInstructionSet()); ++k)
    out.push_back(instructionSetName(static_cast<InstructionSet>(k)));
  return out;
}

Real evaluateSlots(const ContactParams& p, Real dt, bool advance, int kb, int ke,
                   const SlotArrays& a) {
  return advance ? slotsAdvance(p, dt, kb, ke, a) : slotsEvaluate(p, dt, kb, ke, a);
}

const char* kernelInstructionSet() { return instructionSetName(activeInstructionSet()); }

int engineThreads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

void setEngineThreads(int n) {
#if defined(_OPENMP)
  omp_set_num_threads(n < 1 ? 1 : n);
#else
  (void)n;
#endif
}

}  // namespace forcechain
