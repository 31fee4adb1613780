#include "PairKernel.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "Multiversion.h"

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#include <immintrin.h>
#endif

namespace forcechain {

namespace {

struct SlotPointers {
  KinView kin;
  const int* i;
  const int* j;
  const Real* mbar;
  const Real *radI, *radJ;  // the slots' radii (NeighborList::pairRadI, pairRadJ)
  Real *xiX, *xiY;  // springs (HistoryColumns)
  Real *fx, *fy, *ti, *tj;  // slot kb's entries (SlotResults::Layout): index k - kb
  int* sliders;     // scratch, shape (P,): the sliding slots of [kb, ke) from sliders[kb]
  // wet runs: the flags (HistoryColumns) and the bridges' constants (BridgeColumns)
  std::uint8_t* flags;
  BridgeView bridge;
};

constexpr int kBlock = 256;  // slots per pass pair: the sliding marks stay in L1

/// The law of slot @p k in the vector loops: drySlot, or (Wet) wetSlot with the slot's
/// bridge constants and its flags held in 64 bits (a byte beside the law's doubles would
/// set the loop's width: 32 slots per step, spilled). @p xi and (Wet) @p flags: the
/// history, advanced in place if @p advance.
template <bool Wet, Friction Mode = Friction::kCoulomb>
FC_INLINE void slotLaw(const ContactParams& cp, const BridgeView& bridge, long k, const Body& bi,
                       const Body& bj, Real mbar, Real dt, bool advance, Vec2& xi, long& flags,
                       ContactResult& c) {
  if constexpr (Wet) {
    wetSlot<Mode>(cp, bridge[k], bi, bj, mbar, dt, advance, xi, flags, c);
  } else {
    ContactHistory h{xi, 0};  // the dry law leaves flags alone
    drySlot<Mode>(cp, bi, bj, mbar, dt, advance, h, c);
    xi = h.xi;
  }
}

FC_INLINE SlotSummary summarizeSlotsBody(const Real* overlap, int kb, int ke) {
  // Explicit 4-lane vectors, two of them (GCC vector extensions; one register in the
  // AVX2 and AVX-512 copies, two in SSE2's): the compiler does not vectorise a max of
  // doubles by itself, and a running scalar max is a dependent chain that cost 9 % of
  // the dense step. 8-lane vectors were one register only in the AVX-512 copy: the
  // AVX2 copy split them through the stack (store-forwarding stalls, 9 % of its step on
  // a Zen 3). Max is exact, so any order of the reduction gives the same value.
  typedef Real Lanes __attribute__((vector_size(4 * sizeof(Real))));
  typedef long long Counts __attribute__((vector_size(4 * sizeof(long long))));
  Lanes top0 = {0, 0, 0, 0}, top1 = top0;
  Counts count0 = {0, 0, 0, 0}, count1 = count0;
  const Lanes zero = {0, 0, 0, 0};
  int k = kb;
  for (; k + 8 <= ke; k += 8) {
    Lanes o0, o1;
    std::memcpy(&o0, overlap + k, sizeof o0);
    std::memcpy(&o1, overlap + k + 4, sizeof o1);
    top0 = o0 > top0 ? o0 : top0;
    top1 = o1 > top1 ? o1 : top1;
    count0 -= (o0 > zero);  // a true comparison is -1 in every bit
    count1 -= (o1 > zero);
  }
  SlotSummary s;
  for (; k < ke; ++k) {
    s.maxOverlap = std::max(s.maxOverlap, overlap[k]);
    s.touching += overlap[k] > 0;
  }
  for (int l = 0; l < 4; ++l) {
    s.maxOverlap = std::max({s.maxOverlap, top0[l], top1[l]});
    s.touching += static_cast<int>(count0[l] + count1[l]);
  }
  return s;
}

/// The dry law over slots [kb, ke). StuckFirst: every slot as if its contact stuck, then
/// the sliding ones again with the full law (cheaper where few slide); else the full law
/// on every slot. Same operations per slot either way, so the same bits. Returns the
/// largest overlap, the touching slots (each block's overlaps summarised while in L1,
/// never stored) and the sliding ones (for the choice at the next step).
template <bool Advance, bool StuckFirst, bool Wet>
FC_INLINE SlotSummary slotsBody(const PairLaw& law, int kb, int ke, const SlotPointers& a) {
  // the disks' columns (KinView) as restrict pointers: indexed loads become gathers
  const Real* __restrict px = a.kin.x;
  const Real* __restrict py = a.kin.y;
  const Real* __restrict pvx = a.kin.vx;
  const Real* __restrict pvy = a.kin.vy;
  const Real* __restrict pw = a.kin.w;
  const Real* __restrict radI = a.radI;
  const Real* __restrict radJ = a.radJ;
  const int* __restrict I = a.i;
  const int* __restrict J = a.j;
  const Real* __restrict mbar = a.mbar;
  Real* __restrict xiX = a.xiX;
  Real* __restrict xiY = a.xiY;
  Real* __restrict fx = a.fx;
  Real* __restrict fy = a.fy;
  Real* __restrict ti = a.ti;
  Real* __restrict tj = a.tj;
  std::uint8_t* __restrict flags = a.flags;
  const ContactParams cp = law.contact;
  const Real dt = law.dt;
  long flagsIn[Wet ? kBlock : 1], flagsOut[Wet ? kBlock : 1];  // wet: the block's, slotLaw
  long sliding[kBlock];  // 1 where the slot's contact slides (64 bits, like the law's data)
  constexpr Friction Mode = StuckFirst ? Friction::kStuckOnly : Friction::kCoulomb;
  long slid = 0;
  Real overlap[kBlock];  // the block's overlaps [d], for the summary only
  SlotSummary summary;
  int* __restrict sliders = a.sliders + kb;
  int listed = 0;  // sliding slots on the list
  for (int cb = kb; cb < ke; cb += kBlock) {
    const int ce = std::min(ke, cb + kBlock), n = ce - cb;
    if constexpr (Wet)
      for (int k = 0; k < n; ++k) flagsIn[k] = flags[cb + k];
    // Pass 1, every slot: the law as if no contact slid (no cap: its square root and
    // division are a third of the law's cost, and in a dense packing almost no contact
    // slides). Sliding slots are marked.
#pragma GCC ivdep  // the arrays never overlap (GCC ignores restrict on locals)
    for (int k = 0; k < n; ++k) {
      const int i = I[cb + k], j = J[cb + k];
      const Body bi{{px[i], py[i]}, {pvx[i], pvy[i]}, pw[i], radI[cb + k]};
      const Body bj{{px[j], py[j]}, {pvx[j], pvy[j]}, pw[j], radJ[cb + k]};
      const Vec2 before{xiX[cb + k], xiY[cb + k]};
      Vec2 xi = before;
      long fl = Wet ? flagsIn[k] : 0;
      ContactResult c;
      slotLaw<Wet, Mode>(cp, a.bridge, cb + k, bi, bj, mbar[cb + k], dt, Advance, xi, fl, c);
      if constexpr (Advance) {
        const bool keep = StuckFirst && c.sliding;  // pass 2 starts from the old history
        xiX[cb + k] = keep ? before.x : xi.x;
        xiY[cb + k] = keep ? before.y : xi.y;
        if constexpr (Wet) flagsOut[k] = keep ? flagsIn[k] : fl;
      }
      const int r = cb - kb + k;  // the result's index
      fx[r] = c.forceI.x;
      fy[r] = c.forceI.y;
      ti[r] = c.torqueI;
      tj[r] = c.torqueJ;
      overlap[k] = c.overlap;
      sliding[k] = c.sliding;  // not a select to a double: that one blocks the vectoriser
    }
    if constexpr (Wet && Advance)
      for (int k = 0; k < n; ++k) flags[cb + k] = static_cast<std::uint8_t>(flagsOut[k]);
    long anySliding = 0;
#pragma omp simd reduction(+ : anySliding)
    for (int k = 0; k < n; ++k) anySliding += sliding[k];
    slid += anySliding;
    const SlotSummary block = summarizeSlotsBody(overlap, 0, n);  // pass 2 keeps overlaps
    summary.maxOverlap = std::max(summary.maxOverlap, block.maxOverlap);
    summary.touching += block.touching;
    if (!StuckFirst || anySliding == 0) continue;
    // the block's sliding slots onto the list, eight marks at a time (most eights hold
    // none, and a branch per slot mispredicted at every slider)
    for (int k0 = 0; k0 < n; k0 += 8) {
      const int k1 = std::min(n, k0 + 8);
      long any = 0;
      for (int k = k0; k < k1; ++k) any |= sliding[k];
      if (any == 0) continue;
      for (int k = k0; k < k1; ++k) {
        sliders[listed] = cb + k;
        listed += sliding[k] != 0;
      }
    }
  }
  // Pass 2, the sliding slots: the full law from the untouched spring, as vectors over
  // the list (the same operations per slot, so the same bits as evaluating every slot
  // with the cap)
#pragma GCC ivdep  // listed slots are distinct
  for (int c = 0; c < listed; ++c) {
    const int k = sliders[c];
    const int i = I[k], j = J[k];
    const Body bi{{px[i], py[i]}, {pvx[i], pvy[i]}, pw[i], radI[k]};
    const Body bj{{px[j], py[j]}, {pvx[j], pvy[j]}, pw[j], radJ[k]};
    Vec2 xi{xiX[k], xiY[k]};  // the history before pass 1
    long fl = Wet ? flags[k] : 0;
    ContactResult r;
    slotLaw<Wet>(cp, a.bridge, k, bi, bj, mbar[k], dt, Advance, xi, fl, r);
    if constexpr (Advance) {
      xiX[k] = xi.x;
      xiY[k] = xi.y;
      if constexpr (Wet) flags[k] = static_cast<std::uint8_t>(fl);
    }
    const int q = k - kb;  // the result's index
    fx[q] = r.forceI.x;
    fy[q] = r.forceI.y;
    ti[q] = r.torqueI;
    tj[q] = r.torqueJ;
  }
  summary.sliding = static_cast<int>(slid);
  return summary;
}

FC_INLINE void screenColumnsBody(int kb, int ke, const Real* __restrict x,
                                 const Real* __restrict y, const Real* __restrict reach2,
                                 const int* __restrict I, const int* __restrict J,
                                 const Real* __restrict xiX, const Real* __restrict xiY,
                                 const std::uint8_t* __restrict flags,
                                 std::uint8_t* __restrict act) {
  // touching, or with a history to clear or a bridge to follow; one byte per slot, so
  // the loop vectorises (gathers of the two disks' centres; the bound is the slot's,
  // NeighborList::pairReach2)
  for (int k = kb; k < ke; ++k) {
    const int i = I[k], j = J[k];
    const Real dx = x[i] - x[j], dy = y[i] - y[j];
    act[k] = (dx * dx + dy * dy < reach2[k]) | (flags[k] != 0) | (xiX[k] != 0) | (xiY[k] != 0);
  }
}
FC_MULTIVERSION(void, screenColumns,
                (int kb, int ke, const Real* x, const Real* y, const Real* reach2, const int* I,
                 const int* J, const Real* xiX, const Real* xiY, const std::uint8_t* flags,
                 std::uint8_t* act),
                (kb, ke, x, y, reach2, I, J, xiX, xiY, flags, act))

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
/// The screen with AVX-512 gathers written out (GCC emulates them with scalar loads and
/// inserts): the same comparisons as screenColumnsBody, 8 slots per step.
__attribute__((target("avx512f"))) void screenColumnsGathers(
    int kb, int ke, const Real* x, const Real* y, const Real* __restrict reach2,
    const int* __restrict I, const int* __restrict J,
    const Real* __restrict xiX, const Real* __restrict xiY,
    const std::uint8_t* __restrict flags, std::uint8_t* __restrict act) {
  const __m512d zero = _mm512_setzero_pd();
  const __m512i one = _mm512_set1_epi64(1);
  int k = kb;
  for (; k + 8 <= ke; k += 8) {
    const __m256i oi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(I + k));
    const __m256i oj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(J + k));
    // masked gathers: the plain form starts from an undefined vector (GCC 12 warns)
#define FC_GATHER(o, base) _mm512_mask_i32gather_pd(zero, 0xff, o, base, 8)
    const __m512d dx = _mm512_sub_pd(FC_GATHER(oi, x), FC_GATHER(oj, x));
    const __m512d dy = _mm512_sub_pd(FC_GATHER(oi, y), FC_GATHER(oj, y));
#undef FC_GATHER
    const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    __mmask8 m = _mm512_cmp_pd_mask(r2, _mm512_loadu_pd(reach2 + k), _CMP_LT_OQ);
    m |= _mm512_cmp_pd_mask(_mm512_loadu_pd(xiX + k), zero, _CMP_NEQ_UQ);
    m |= _mm512_cmp_pd_mask(_mm512_loadu_pd(xiY + k), zero, _CMP_NEQ_UQ);
    const __m512i f =
        _mm512_maskz_cvtepu8_epi64(0xff, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(
                                              flags + k)));
    m |= _mm512_test_epi64_mask(f, f);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(act + k),
                     _mm512_maskz_cvtepi64_epi8(0xff, _mm512_maskz_mov_epi64(m, one)));
  }
  screenColumnsBody(k, ke, x, y, reach2, I, J, xiX, xiY, flags, act);
}

/// The screen's AVX2 copy by hand, 4 slots per step, the centres by scalar loads: GCC
/// vectorised screenColumnsBody by its byte output, 32 slots per step, and spilled
/// (28-33 % of the dilute step on a Zen 3). The same comparisons.
__attribute__((target("avx2"))) void screenColumnsAvx2Lanes(
    int kb, int ke, const Real* __restrict x, const Real* __restrict y,
    const Real* __restrict reach2, const int* __restrict I,
    const int* __restrict J, const Real* __restrict xiX, const Real* __restrict xiY,
    const std::uint8_t* __restrict flags, std::uint8_t* __restrict act) {
  const __m256d zero = _mm256_setzero_pd();
  int k = kb;
  for (; k + 4 <= ke; k += 4) {
    const int *i = I + k, *j = J + k;
    const __m256d dx = _mm256_sub_pd(_mm256_set_pd(x[i[3]], x[i[2]], x[i[1]], x[i[0]]),
                                     _mm256_set_pd(x[j[3]], x[j[2]], x[j[1]], x[j[0]]));
    const __m256d dy = _mm256_sub_pd(_mm256_set_pd(y[i[3]], y[i[2]], y[i[1]], y[i[0]]),
                                     _mm256_set_pd(y[j[3]], y[j[2]], y[j[1]], y[j[0]]));
    const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d near = _mm256_cmp_pd(r2, _mm256_loadu_pd(reach2 + k), _CMP_LT_OQ);
    const __m256d spring =
        _mm256_or_pd(_mm256_cmp_pd(_mm256_loadu_pd(xiX + k), zero, _CMP_NEQ_UQ),
                     _mm256_cmp_pd(_mm256_loadu_pd(xiY + k), zero, _CMP_NEQ_UQ));
    const int m = _mm256_movemask_pd(_mm256_or_pd(near, spring));
    for (int l = 0; l < 4; ++l)
      act[k + l] = static_cast<std::uint8_t>(((m >> l) & 1) | (flags[k + l] != 0));
  }
  screenColumnsBody(k, ke, x, y, reach2, I, J, xiX, xiY, flags, act);
}
#endif

/// The dilute path's listed slots: the full law on slots listed[0..count) (a screen's
/// survivors, so no lane is wasted on pairs far apart), results packed by position in
/// the list.
struct ListedPointers {
  KinView kin;
  const int* listed;
  const int* i;
  const int* j;
  const Real* mbar;
  Real *xiX, *xiY;
  Real *fx, *fy, *ti, *tj, *overlap;  // shape (count,)
  Real *springX, *springY;            // the advanced springs, shape (count,)
  // wet runs: the flags (HistoryColumns), theirs packed by position in the list (64
  // bits, as in the kernel; before, then advanced), the bridges' constants (BridgeColumns)
  std::uint8_t* flags;
  long* packedFlags;
  BridgeView bridge;
};

template <bool Advance, bool Wet>
FC_INLINE void listedBody(const PairLaw& law, int count, const ListedPointers& a) {
  // the disks through KinView::body: under ivdep GCC gathers from its columns as from
  // restrict pointers (the same vector code)
  const ListedPointers p = a;
  if constexpr (Wet)
    for (int c = 0; c < count; ++c) p.packedFlags[c] = p.flags[p.listed[c]];
#pragma GCC ivdep  // listed slots are distinct
  for (int c = 0; c < count; ++c) {
    const int k = p.listed[c];
    Vec2 xi{p.xiX[k], p.xiY[k]};
    long flags = Wet ? p.packedFlags[c] : 0;
    ContactResult r;
    slotLaw<Wet>(law.contact, p.bridge, k, p.kin.body(p.i[k]), p.kin.body(p.j[k]), p.mbar[k],
                 law.dt, Advance, xi, flags, r);
    if constexpr (Advance) {  // packed: a store to xiX[k] would be a scatter, which
      p.springX[c] = xi.x;    // AVX2 lacks (GCC left that copy's loop scalar)
      p.springY[c] = xi.y;
      if constexpr (Wet) p.packedFlags[c] = flags;
    }
    p.fx[c] = r.forceI.x;
    p.fy[c] = r.forceI.y;
    p.ti[c] = r.torqueI;
    p.tj[c] = r.torqueJ;
    p.overlap[c] = r.overlap;
  }
  if constexpr (Advance)
    for (int c = 0; c < count; ++c) {  // after the loop: every slot read its old history
      const int k = p.listed[c];
      p.xiX[k] = p.springX[c];
      p.xiY[k] = p.springY[c];
      if constexpr (Wet) p.flags[k] = static_cast<std::uint8_t>(p.packedFlags[c]);
    }
}
#define FC_LISTED_PARAMS (const PairLaw& law, int count, const ListedPointers& a)
FC_MULTIVERSION_OF(void, listedAdvance, (listedBody<true, false>), FC_LISTED_PARAMS,
                   (law, count, a))
FC_MULTIVERSION_OF(void, listedEvaluate, (listedBody<false, false>), FC_LISTED_PARAMS,
                   (law, count, a))
FC_MULTIVERSION_OF(void, listedAdvanceWet, (listedBody<true, true>), FC_LISTED_PARAMS,
                   (law, count, a))
FC_MULTIVERSION_OF(void, listedEvaluateWet, (listedBody<false, true>), FC_LISTED_PARAMS,
                   (law, count, a))
#undef FC_LISTED_PARAMS

struct WallSlotPointers {
  KinView kin;
  WallView walls;
  const int* i;
  const int* w;
  const Real* mbar;
  Real *xiX, *xiY;
  Real *fx, *fy, *tq, *overlap;
  std::uint8_t* flags;  // wet runs (HistoryColumns)
  BridgeView bridge;    // wet runs (BridgeColumns)
};

template <bool Advance, bool Wet>
FC_INLINE void wallSlotsBody(const PairLaw& law, int kb, int ke, const WallSlotPointers& a) {
  // the wall pairs as the disk slots: every slot, results selected (zeros where apart;
  // a disk's sum never holds -0, so adding them changes nothing); wet, in blocks whose
  // flags are held in 64 bits (as the disk slots' kernel)
  const KinView kin = a.kin;
  const int* __restrict I = a.i;
  const int* __restrict W = a.w;
  const Real* __restrict wx = a.walls.x;
  const Real* __restrict wy = a.walls.y;
  const Real* __restrict wvx = a.walls.vx;
  const Real* __restrict wvy = a.walls.vy;
  const Real* __restrict mbar = a.mbar;
  Real* __restrict xiX = a.xiX;
  Real* __restrict xiY = a.xiY;
  Real* __restrict fx = a.fx;
  Real* __restrict fy = a.fy;
  Real* __restrict tq = a.tq;
  Real* __restrict overlap = a.overlap;
  std::uint8_t* __restrict flags = a.flags;
  const ContactParams cp = law.contact;
  const Real dt = law.dt;
  long packed[Wet ? kBlock : 1];
  for (int cb = kb; cb < ke; cb += kBlock) {
    const int ce = std::min(ke, cb + kBlock);
    if constexpr (Wet)
      for (int k = cb; k < ce; ++k) packed[k - cb] = flags[k];
#pragma GCC ivdep
    for (int k = cb; k < ce; ++k) {
      const int i = I[k], w = W[k];
      const Body bi = kin.body(i);
      const Body bw{{wx[w], wy[w]}, {wvx[w], wvy[w]}, 0, kWallRadius};
      Vec2 xi{xiX[k], xiY[k]};
      long fl = Wet ? packed[k - cb] : 0;
      ContactResult c;
      slotLaw<Wet>(cp, a.bridge, k, bi, bw, mbar[k], dt, Advance, xi, fl, c);
      if constexpr (Wet) packed[k - cb] = fl;
      if constexpr (Advance) {
        xiX[k] = xi.x;
        xiY[k] = xi.y;
      }
      fx[k] = c.forceI.x;
      fy[k] = c.forceI.y;
      tq[k] = c.torqueI;
      overlap[k] = c.overlap;
    }
    if constexpr (Wet && Advance)
      for (int k = cb; k < ce; ++k) flags[k] = static_cast<std::uint8_t>(packed[k - cb]);
  }
}
#define FC_WALLS_PARAMS (const PairLaw& law, int kb, int ke, const WallSlotPointers& a)
FC_MULTIVERSION_OF(void, wallSlotsAdvance, (wallSlotsBody<true, false>), FC_WALLS_PARAMS,
                   (law, kb, ke, a))
FC_MULTIVERSION_OF(void, wallSlotsEvaluate, (wallSlotsBody<false, false>), FC_WALLS_PARAMS,
                   (law, kb, ke, a))
FC_MULTIVERSION_OF(void, wallSlotsAdvanceWet, (wallSlotsBody<true, true>), FC_WALLS_PARAMS,
                   (law, kb, ke, a))
FC_MULTIVERSION_OF(void, wallSlotsEvaluateWet, (wallSlotsBody<false, true>), FC_WALLS_PARAMS,
                   (law, kb, ke, a))
#undef FC_WALLS_PARAMS

// the kernel's copies: advancing stuck-first, advancing with the full law, read-only;
// dry and wet
#define FC_SLOTS_PARAMS (const PairLaw& law, int kb, int ke, const SlotPointers& a)
#define FC_SLOTS_ARGS (law, kb, ke, a)
FC_MULTIVERSION_OF(SlotSummary, slotsAdvance, (slotsBody<true, true, false>), FC_SLOTS_PARAMS,
                   FC_SLOTS_ARGS)
FC_MULTIVERSION_OF(SlotSummary, slotsAdvanceFull, (slotsBody<true, false, false>),
                   FC_SLOTS_PARAMS, FC_SLOTS_ARGS)
FC_MULTIVERSION_OF(SlotSummary, slotsEvaluate, (slotsBody<false, false, false>),
                   FC_SLOTS_PARAMS, FC_SLOTS_ARGS)
FC_MULTIVERSION_OF(SlotSummary, slotsAdvanceWet, (slotsBody<true, true, true>), FC_SLOTS_PARAMS,
                   FC_SLOTS_ARGS)
FC_MULTIVERSION_OF(SlotSummary, slotsAdvanceFullWet, (slotsBody<true, false, true>),
                   FC_SLOTS_PARAMS, FC_SLOTS_ARGS)
FC_MULTIVERSION_OF(SlotSummary, slotsEvaluateWet, (slotsBody<false, false, true>),
                   FC_SLOTS_PARAMS, FC_SLOTS_ARGS)
#undef FC_SLOTS_PARAMS
#undef FC_SLOTS_ARGS
FC_MULTIVERSION(SlotSummary, summarizeSlots, (const Real* overlap, int kb, int ke),
                (overlap, kb, ke))

/// The per-disk sums, one vector per group of kGroup disks: each term step gathers one
/// result per lane (its disk's next term, or the zero entry), so no loop exit depends
/// on one disk's number of terms (the per-disk loop mispredicted about once per disk).
/// Each lane adds its disk's terms in their order, so the bits are the per-disk loop's.
void gatherGroupsPortable(int g0, int g1, const int* __restrict groupStart,
                          const int* __restrict groupTerm, const Real* __restrict sfx,
                          const Real* __restrict sfy, const Real* __restrict st, int half,
                          Real* __restrict Fx, Real* __restrict Fy, Real* __restrict Tq) {
  constexpr int G = NeighborList::kGroup;
  for (int g = g0; g < g1; ++g) {
    Real ax[G] = {}, ay[G] = {}, at[G] = {};
    for (int o = groupStart[g]; o < groupStart[g + 1]; o += G)
      for (int l = 0; l < G; ++l) {
        const int q = groupTerm[o + l];
        ax[l] += SlotResults::forceOf(sfx, q, half);
        ay[l] += SlotResults::forceOf(sfy, q, half);
        at[l] += st[q];
      }
    for (int l = 0; l < G; ++l) {
      Fx[G * g + l] = ax[l];
      Fy[G * g + l] = ay[l];
      Tq[G * g + l] = at[l];
    }
  }
}

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
/// The same with AVX-512 gathers, written out: GCC does not vectorise the lane loop with
/// gathers (it emulates them with scalar loads). Same additions in the same order.
__attribute__((target("avx512f"))) void gatherGroupsAvx512(
    int g0, int g1, const int* __restrict groupStart, const int* __restrict groupTerm,
    const Real* __restrict sfx, const Real* __restrict sfy, const Real* __restrict st, int half,
    Real* __restrict Fx, Real* __restrict Fy, Real* __restrict Tq) {
  // 256-bit integer ops for the indices (the 512-bit casts' undefined halves make GCC 12
  // warn); half <= q < 2 half as two signed compares (indices are below 2^31)
  const __m256i vHalf = _mm256_set1_epi32(half), halfLess1 = _mm256_set1_epi32(half - 1),
                twoHalf = _mm256_set1_epi32(2 * half);
  const __m512i sign = _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL));
  static_assert(NeighborList::kGroup == 8, "one 512-bit vector of doubles per group");
  for (int g = g0; g < g1; ++g) {
    __m512d ax = _mm512_setzero_pd(), ay = _mm512_setzero_pd(), at = _mm512_setzero_pd();
    // every lane gathered; the masked form because the plain one starts from an
    // undefined vector (GCC 12 warns -Wmaybe-uninitialized)
    const __m512d none = _mm512_setzero_pd();
    for (int o = groupStart[g]; o < groupStart[g + 1]; o += 8) {
      const __m256i q = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(groupTerm + o));
      // a j-side force (half <= q < 2 half) is slot q - half's, negated (forceTerm)
      const __m256i jSide = _mm256_and_si256(_mm256_cmpgt_epi32(q, halfLess1),
                                             _mm256_cmpgt_epi32(twoHalf, q));
      const __m256i qf = _mm256_sub_epi32(q, _mm256_and_si256(jSide, vHalf));
      const __mmask8 j =
          static_cast<__mmask8>(_mm256_movemask_ps(_mm256_castsi256_ps(jSide)));
      // (a macro: a lambda would not inherit this function's target)
#define FC_NEGATED(v)                                                              \
  _mm512_castsi512_pd(_mm512_mask_xor_epi64(_mm512_castpd_si512(v), j, _mm512_castpd_si512(v), \
                                            sign))
      const __m512d gx = _mm512_mask_i32gather_pd(none, 0xff, qf, sfx, 8);
      const __m512d gy = _mm512_mask_i32gather_pd(none, 0xff, qf, sfy, 8);
      ax = _mm512_add_pd(ax, FC_NEGATED(gx));
      ay = _mm512_add_pd(ay, FC_NEGATED(gy));
#undef FC_NEGATED
      at = _mm512_add_pd(at, _mm512_mask_i32gather_pd(none, 0xff, q, st, 8));
    }
    _mm512_storeu_pd(Fx + 8 * g, ax);
    _mm512_storeu_pd(Fy + 8 * g, ay);
    _mm512_storeu_pd(Tq + 8 * g, at);
  }
}

/// Four results, entries e[0..4), in one vector (scalar loads and inserts: Zen 3
/// gathers are slower).
__attribute__((target("avx2"))) inline __m256d loadLanes(const Real* v, const int* e) {
  return _mm256_set_pd(v[e[3]], v[e[2]], v[e[1]], v[e[0]]);
}

/// The sign bits to flip for four terms q: those of j-side forces (half <= q < 2 half),
/// forceTerm's test as one vector compare.
__attribute__((target("avx2"))) inline __m256d jSideSigns(const int* q, __m128i halfLess1,
                                                          __m128i twoHalf, __m256i sign) {
  const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
  const __m128i j = _mm_and_si128(_mm_cmpgt_epi32(v, halfLess1), _mm_cmpgt_epi32(twoHalf, v));
  return _mm256_castsi256_pd(_mm256_and_si256(_mm256_cvtepi32_epi64(j), sign));
}

/// The per-disk sums for the AVX2 copy: a group of 8 disks as two vectors of 4 lanes,
/// each lane's result loaded by itself and its sign flipped by a mask. (The portable
/// loop, which this copy ran before, branched on every term's sign: 27 % of the dense
/// step on a Zen 3; AVX2 gathers took 10 % more of the step than these loads.) Same
/// additions in the same order.
__attribute__((target("avx2"))) void gatherGroupsAvx2(
    int g0, int g1, const int* __restrict groupStart, const int* __restrict groupTerm,
    const Real* __restrict sfx, const Real* __restrict sfy, const Real* __restrict st, int half,
    Real* __restrict Fx, Real* __restrict Fy, Real* __restrict Tq) {
  const __m128i halfLess1 = _mm_set1_epi32(half - 1), twoHalf = _mm_set1_epi32(2 * half);
  const __m256i sign = _mm256_set1_epi64x(static_cast<long long>(0x8000000000000000ULL));
  static_assert(NeighborList::kGroup == 8, "two 256-bit vectors of doubles per group");
  for (int g = g0; g < g1; ++g) {
    // lanes 0-3 and 4-7, each its own accumulators (no array: GCC kept those on the stack)
    __m256d ax0 = _mm256_setzero_pd(), ay0 = ax0, at0 = ax0, ax1 = ax0, ay1 = ax0, at1 = ax0;
    for (int o = groupStart[g]; o < groupStart[g + 1]; o += 8) {
      const int* q = groupTerm + o;
      int e[8];  // the force entries (forceTerm), the torque's being q
      for (int l = 0; l < 8; ++l) e[l] = SlotResults::forceTerm(q[l], half).entry;
      const __m256d s0 = jSideSigns(q, halfLess1, twoHalf, sign);
      const __m256d s1 = jSideSigns(q + 4, halfLess1, twoHalf, sign);
      ax0 = _mm256_add_pd(ax0, _mm256_xor_pd(loadLanes(sfx, e), s0));
      ay0 = _mm256_add_pd(ay0, _mm256_xor_pd(loadLanes(sfy, e), s0));
      at0 = _mm256_add_pd(at0, loadLanes(st, q));
      ax1 = _mm256_add_pd(ax1, _mm256_xor_pd(loadLanes(sfx, e + 4), s1));
      ay1 = _mm256_add_pd(ay1, _mm256_xor_pd(loadLanes(sfy, e + 4), s1));
      at1 = _mm256_add_pd(at1, loadLanes(st, q + 4));
    }
    _mm256_storeu_pd(Fx + 8 * g, ax0);
    _mm256_storeu_pd(Fy + 8 * g, ay0);
    _mm256_storeu_pd(Tq + 8 * g, at0);
    _mm256_storeu_pd(Fx + 8 * g + 4, ax1);
    _mm256_storeu_pd(Fy + 8 * g + 4, ay1);
    _mm256_storeu_pd(Tq + 8 * g + 4, at1);
  }
}
#endif

}  // namespace

void SlotResults::resize(const NeighborList& list) {
  // every entry is written before it is read (the SIMD kernel writes each slot's, the
  // one-pair loops zero theirs first), except the groups' zero
  const size_t P = list.nbr.size(), W = list.wNbr.size();
  woverlap.resize(W);
  slots = P;
  for (Column<Real>* c : {&fx, &fy, &torque}) {
    c->resize(2 * P + W + 1);
    (*c)[2 * P + W] = 0;
  }
  overlap.resize(P);
  springX.resize(P);
  springY.resize(P);
  packedFlags.resize(P);
  active.resize(P);
  listed.resize(P);
  useGlobal(list);
}

void SlotResults::useGlobal(const NeighborList& list) {
  const long P = static_cast<long>(slots);
  layout = Layout{fx.data(), fy.data(), torque.data(), P, 2 * P, list.term.data(),
                  list.groupTerm.data()};
}

bool SlotResults::useRing(const NeighborList& list) {
  if (!list.ringBuffers) {
    useGlobal(list);
    return false;
  }
  const long RS = long(list.ringBuffers) * list.ringSlots;
  const size_t size = 2 * RS + list.wNbr.size() + 1;
  if (ringFx.size() != size) {  // the last entry stays 0; each other is written before read
    ringFx.assign(size, 0);
    ringFy.assign(size, 0);
    ringTorque.assign(size, 0);
  }
  layout = Layout{ringFx.data(), ringFy.data(), ringTorque.data(), RS, 2 * RS,
                  list.ringTerm.data(), list.ringGroupTerm.data()};
  return true;
}

void gatherGroups(int g0, int g1, const NeighborList& list, const SlotResults& s, Disks& D) {
  // the AVX-512 and AVX2 copies by hand; the SSE2 copy the portable loop
  const SlotResults::Layout& L = s.layout;
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
  if (activeInstructionSet() == InstructionSet::Avx512)
    return gatherGroupsAvx512(g0, g1, list.groupStart.data(), L.groupTerm, L.fx, L.fy, L.torque,
                              static_cast<int>(L.half), D.fx.data(), D.fy.data(), D.tq.data());
  if (activeInstructionSet() == InstructionSet::Avx2)
    return gatherGroupsAvx2(g0, g1, list.groupStart.data(), L.groupTerm, L.fx, L.fy, L.torque,
                            static_cast<int>(L.half), D.fx.data(), D.fy.data(), D.tq.data());
#endif
  gatherGroupsPortable(g0, g1, list.groupStart.data(), L.groupTerm, L.fx, L.fy, L.torque,
                       static_cast<int>(L.half), D.fx.data(), D.fy.data(), D.tq.data());
}

void screenSlots(int kb, int ke, const KinView& kin, const NeighborList& list,
                 std::uint8_t* act) {
  // the AVX-512 and AVX2 copies by hand; the SSE2 copy the portable loop
  const Real* reach2 = list.pairReach2.data();
  const int *I = list.pairI.data(), *J = list.nbr.data();
  const Real *xiX = list.hist.xiX.data(), *xiY = list.hist.xiY.data();
  const std::uint8_t* flags = list.hist.flags.data();
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
  if (activeInstructionSet() == InstructionSet::Avx512)
    return screenColumnsGathers(kb, ke, kin.x, kin.y, reach2, I, J, xiX, xiY, flags, act);
  if (activeInstructionSet() == InstructionSet::Avx2)
    return screenColumnsAvx2Lanes(kb, ke, kin.x, kin.y, reach2, I, J, xiX, xiY, flags, act);
#endif
  screenColumns(kb, ke, kin.x, kin.y, reach2, I, J, xiX, xiY, flags, act);
}

void evaluateListedSlots(const PairLaw& law, bool advance, const int* listed, int count,
                         const KinView& kin, NeighborList& list, SlotResults& out) {
  const ListedPointers a{kin, listed, list.pairI.data(), list.nbr.data(), list.pairMbar.data(),
                         list.hist.xiX.data(), list.hist.xiY.data(), out.fx.data(),
                         out.fy.data(), out.torque.data(), out.torque.data() + out.slots,
                         out.overlap.data(), out.springX.data(), out.springY.data(),
                         list.hist.flags.data(), out.packedFlags.data(), list.bridge.view()};
  if (law.bridge.enabled)
    advance ? listedAdvanceWet(law, count, a) : listedEvaluateWet(law, count, a);
  else
    advance ? listedAdvance(law, count, a) : listedEvaluate(law, count, a);
}

Real evaluateWallSlots(const PairLaw& law, bool advance, int kb, int ke, const KinView& kin,
                       const WallView& walls, NeighborList& list, SlotResults& out) {
  const WallSlotPointers a{kin,
                           walls,
                           list.wPairI.data(),
                           list.wNbr.data(),
                           list.wMbar.data(),
                           list.wHist.xiX.data(),
                           list.wHist.xiY.data(),
                           out.layout.fx + out.layout.walls,
                           out.layout.fy + out.layout.walls,
                           out.layout.torque + out.layout.walls,
                           out.woverlap.data(),
                           list.wHist.flags.data(),
                           list.wBridge.view()};
  if (law.bridge.enabled)
    advance ? wallSlotsAdvanceWet(law, kb, ke, a) : wallSlotsEvaluateWet(law, kb, ke, a);
  else
    advance ? wallSlotsAdvance(law, kb, ke, a) : wallSlotsEvaluate(law, kb, ke, a);
  return summarizeSlots(out.woverlap.data(), kb, ke).maxOverlap;
}

SlotSummary evaluateSlots(const PairLaw& law, bool advance, bool stuckFirst, int kb, int ke,
                          const KinView& kin, NeighborList& list, SlotResults& out, long entry) {
  const SlotResults::Layout& L = out.layout;
  const SlotPointers a{kin,
                       list.pairI.data(),
                       list.nbr.data(),
                       list.pairMbar.data(),
                       list.pairRadI.data(),
                       list.pairRadJ.data(),
                       list.hist.xiX.data(),
                       list.hist.xiY.data(),
                       L.fx + entry,
                       L.fy + entry,
                       L.torque + entry,
                       L.torque + entry + L.half,
                       out.listed.data(),
                       list.hist.flags.data(),
                       list.bridge.view()};
  if (law.bridge.enabled)
    return !advance     ? slotsEvaluateWet(law, kb, ke, a)
           : stuckFirst ? slotsAdvanceWet(law, kb, ke, a)
                        : slotsAdvanceFullWet(law, kb, ke, a);
  return !advance     ? slotsEvaluate(law, kb, ke, a)
         : stuckFirst ? slotsAdvance(law, kb, ke, a)
                      : slotsAdvanceFull(law, kb, ke, a);
}

}  // namespace forcechain
