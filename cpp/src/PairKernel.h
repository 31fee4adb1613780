#pragma once
/// The contact law over a range of Verlet-list slots, with SIMD where the CPU has it.
/// Every slot is evaluated (touching or not) and its result selected, so the loop has no
/// branch: a slot that does not touch yields exact zeros and, when advancing, a cleared
/// spring. The CPU driver then adds the per-slot results in its fixed per-disk order.
#include "forcechain/contact/ContactLaw.h"

namespace forcechain {

/// Per-slot arrays of the half Verlet list (slot k is the pair i[k] < j[k]).
struct SlotArrays {
  const Real* kin;        ///< 6 per disk: x, y [d], vx, vy [d / tau_c], omega [1 / tau_c], radius [d]
  const int* i;           ///< shape (P,)
  const int* j;           ///< shape (P,)
  const Real* mbar;       ///< reduced masses [m], shape (P,)
  ContactHistory* hist;   ///< springs, shape (P,): read, and written when advancing
  Real* fx;               ///< force on i [m d / tau_c^2], shape (P,)
  Real* fy;
  Real* ti;               ///< torque on i [m d^2 / tau_c^2], shape (P,)
  Real* tj;               ///< torque on j
  Real* overlap;          ///< overlap x where touching, else 0 [d], shape (P,)
};

/// The dry contact law (touchingContact, SPEC §4) for slots [kb, ke). One build carries
/// SSE2, AVX2 and AVX-512 versions (Multiversion.h), the best the CPU has unless told
/// otherwise; each performs the scalar law's
/// operations in the same order without FMA contraction, so the bits never depend on
/// the CPU. Keeps no flags: a spring is zero whenever its pair does not touch (the
/// invariant of ContactHistory). Returns the largest overlap [d].
Real evaluateSlots(const ContactParams& p, Real dt, bool advance, int kb, int ke,
                   const SlotArrays& a);

/// The instruction set of the kernel version running now: "avx512f", "avx2" or "sse2".
const char* kernelInstructionSet();

/// OpenMP threads of one realization's step (1 without OpenMP), and setting them.
int engineThreads();
void setEngineThreads(int n);

}  // namespace forcechain
