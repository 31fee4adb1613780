#include "System.h"

#if defined(_OPENMP)
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "forcechain/core/Health.h"
#include "forcechain/neighbor/RebuildCriterion.h"
#include "Team.h"

namespace forcechain {

namespace {
SystemParams withParams(SystemParams p) {
  p.contact = withReciprocals(p.contact);
  p.bridge = withDerived(p.bridge);
  return p;
}
constexpr std::int64_t kHealthEvery = 1024;  // steps between numerical-health checks
constexpr int kMinDisksThreaded = 1000;  // fewer disks: one thread (barriers would dominate)
}  // namespace

System::System(const SystemParams& params, std::vector<Real> x, std::vector<Real> y,
               std::vector<Real> d, std::vector<Real> m, std::vector<Real> vx,
               std::vector<Real> vy, std::vector<Real> w)
    : m_p(withParams(params)),
      m_disks(std::move(x), std::move(y), std::move(d), std::move(m), std::move(vx),
              std::move(vy), std::move(w)),
      m_walls(params.walls),
      m_integrator(params.integrator, params.dt, params.gearC0, m_disks.size(), params.drag),
      m_skin(params.skin) {
  m_order.resize(m_disks.size());
  std::iota(m_order.begin(), m_order.end(), 0);  // the user's order until the first reorder
  m_place = m_order;
  m_list.setBridge(m_p.bridge);
  // Forces of the initial state without advancing the history (as LAMMPS's setup).
  m_disks.separateEvaluationVelocities(m_integrator.usesGear());
  computeForces(false);
  m_integrator.start(m_disks);
}

void System::setWallSpeed(Real vc) { m_walls.setSpeed(vc, time()); }

// ---------------------------------------------------------------- neighbour list

void System::rebuildList(std::int64_t step, bool ranOut) {
  startRebuild(step, ranOut, 1);
  m_list.rebuildRows(0);
  m_list.placeChunks();
  m_list.copyChunk(0);
  endRebuild(step);
}

void System::startRebuild(std::int64_t step, bool ranOut, int chunks) {
  if (m_p.adaptiveSkin && ranOut)  // the touching share the path choice uses (isDense)
    m_skin = adaptedSkin(m_skin, m_p.bridgeRange, step - m_listBuiltAt,
                         isDense(static_cast<int>(m_list.touchingAtBuild()),
                                 static_cast<int>(m_list.nbr.size()), m_p.bridge.enabled));
  m_list.beginRebuild(m_disks.view(), m_walls, m_skin, chunks);
}

void System::endRebuild(std::int64_t step) {
  m_list.finishRebuild();
  m_slots.resize(m_list);
  m_listBuiltAt = step;
}

void System::resumeSkin(Real skin) {
  if (!m_p.adaptiveSkin || !std::isfinite(skin)) return;
  const Real b = m_p.bridgeRange;
  m_skin = b + std::clamp(skin - b, std::max(kMinRoom, b), kMaxRoom);
}

bool System::needsRebuild(Real maxDisk) const {
  return listNeedsRebuild(maxDisk, m_list.maxWallDisplacement(m_walls), m_skin,
                          m_p.bridgeRange);
}

void System::maybeRebuild() {
  if (!m_list.valid()) return rebuildList(m_step, false);
  const Disks& D = m_disks;
  if (needsRebuild(std::sqrt(m_list.maxDisplacement2(D.x.data(), D.y.data(), 0, size()))))
    rebuildList(m_step, true);
}

void System::neighborPairs(std::vector<int>& pi, std::vector<int>& pj, std::vector<int>& wi,
                           std::vector<int>& wj) const {
  pi.clear(); pj.clear(); wi.clear(); wj.clear();
  const NeighborList& L = m_list;
  if (L.rowStart.empty()) return;
  for (int i = 0; i < size(); ++i) {
    for (int k = L.rowStart[i]; k < L.rowStart[i + 1]; ++k) {
      const int a = m_order[i], b = m_order[L.nbr[k]];  // the user's indices, i < j
      pi.push_back(std::min(a, b));
      pj.push_back(std::max(a, b));
    }
    for (int k = L.wRowStart[i]; k < L.wRowStart[i + 1]; ++k) {
      wi.push_back(m_order[i]);
      wj.push_back(L.wNbr[k]);
    }
  }
}

// ---------------------------------------------------------------- forces (docs/model.md#contact-law)

void System::computeForces(bool advance) {
  maybeRebuild();
  pairForces(advance);
}

Real System::pairForces(bool advance, Joined joined) {
  // one thread (the threaded step has its own phases, same bits)
  Real maxOverlap = 0;
  const Real d2 = m_p.bridge.enabled ? forcesSerial<true>(advance, maxOverlap, joined)
                                     : forcesSerial<false>(advance, maxOverlap, joined);
  m_maxOverlapSeen = std::max(m_maxOverlapSeen, maxOverlap);
  return d2;
}

Real System::integrateJoined(const StepArrays& a, Joined joined, int b, int e) {
  if (joined == Joined::Kick) m_integrator.correct(a.disks, b, e);
  if (joined != Joined::KickDrift) return 0;
  return m_integrator.correctAndPredict(a.disks, b, e, a.list.refX(), a.list.refY());
}

template <bool Wet>
Real System::forcesSerial(bool advance, Real& maxOverlap, Joined joined) {
  // Dense (enough of the listed pairs touched at the last step: isDense): the SIMD kernel
  // writes every slot's result, then each disk gathers its sum in the fixed order (the
  // threaded step's two phases, on one thread). Otherwise (dilute) the scalar loop.
  // Same law, same order, same bits, dry or wet.
  const int N = size();
  const WallView walls = m_walls.view();
  if (blockedPath()) {
    // in blocks of rows, each block's sums right after its slots: a disk's terms all
    // come from rows up to its own, so its results are summed while still in cache
    // (the slot results of N = 18000, ~4 MB, no longer pass through L3); then the
    // integrator's part joined to this pass, if any (Joined); the blocks' results in the
    // list's ring, which stays in cache, where it has one
    std::uint8_t anyDense = 0;
    Real d2 = 0;
    m_list.ensureRing();
    const bool ring = m_slots.useRing(m_list);
    constexpr int B = NeighborList::kBlockRows;
    for (int r0 = 0; r0 < N; r0 += B) {
      const int r1 = std::min(N, r0 + B);
      const long entry = ring ? m_list.ringEntry(r0 / B) : m_list.rowStart[r0];
      std::uint8_t dense = 1;
      pairSlots<Wet>(members(), walls, r0, r1, advance, entry, maxOverlap, dense,
                     m_serialStuckFirst);
      gatherRows(r0, r1, m_disks, m_list, m_slots);
      anyDense |= dense;
      d2 = std::max(d2, integrateJoined(members(), joined, r0, r1));
    }
    m_serialDense = anyDense;
    m_slots.useGlobal(m_list);
    return d2;
  }
  std::fill(m_disks.fx.begin(), m_disks.fx.end(), Real(0));
  std::fill(m_disks.fy.begin(), m_disks.fy.end(), Real(0));
  std::fill(m_disks.tq.begin(), m_disks.tq.end(), Real(0));
  const int touching =
      scalarRows(law(), advance, 0, N, m_disks, walls, m_list, m_slots, maxOverlap);
  m_serialDense = isDense(touching, static_cast<int>(m_list.nbr.size()), Wet);
  return integrateJoined(members(), joined, 0, N);
}

template <bool Wet>
void System::pairSlots(const StepArrays& a, const WallView& walls, int b, int e, bool advance,
                       long entry, Real& maxOverlap, std::uint8_t& dense,
                       std::uint8_t& stuckFirst) {
  // The slots of rows [b, e), each written by exactly one thread, into the results'
  // layout in use, the first at @p entry, and the wall slots of those rows (for
  // gatherRows). Dense: the SIMD kernel; else one pair at a time (same law, same bits).
  // @p dense, @p stuckFirst: this thread's choices, updated from the shares of touching
  // and of sliding pairs.
  const int kb = a.list.rowStart[b], ke = a.list.rowStart[e];
  maxOverlap = std::max(maxOverlap, evaluateWallSlots(law(), advance, a.list.wRowStart[b],
                                                      a.list.wRowStart[e], a.disks.kin(),
                                                      walls, a.list, a.slots));
  if (dense && m_pairPath != PairPath::Scalar) {
    const bool form = m_pairPath == PairPath::Auto ? stuckFirst != 0
                                                   : m_pairPath == PairPath::SimdStuckFirst;
    const SlotSummary s =
        evaluateSlots(law(), advance, form, kb, ke, a.disks.kin(), a.list, a.slots, entry);
    maxOverlap = std::max(maxOverlap, s.maxOverlap);
    dense = isDense(s.touching, ke - kb, Wet);
    if (advance) stuckFirst = stuckFirstPays(s);  // read-only evaluations count no sliding
    return;
  }
  const int touching =
      scalarSlots(law(), advance, b, e, a.disks.kin(), a.list, a.slots, entry, maxOverlap);
  dense = isDense(touching, ke - kb, Wet);
}

void System::currentForces(std::vector<Real>& fx, std::vector<Real>& fy, std::vector<Real>& tq) {
  Disks& D = m_disks;
  Column<Real> keepX = D.fx, keepY = D.fy, keepT = D.tq;
  const Real keepOverlap = m_maxOverlapSeen;
  computeForces(false);
  fx = userOrder(D.fx);
  fy = userOrder(D.fy);
  tq = userOrder(D.tq);
  D.fx = std::move(keepX);
  D.fy = std::move(keepY);
  D.tq = std::move(keepT);
  m_maxOverlapSeen = keepOverlap;
}

// ---------------------------------------------------------------- time loop (docs/model.md#time-integration)

std::string System::step(std::int64_t n) {
  // runs up to each multiple of reorderEvery, then reorder: a run ends on a whole step,
  // as any call does, so where the runs end changes no bit
  const std::int64_t every = m_p.reorderEvery;
  while (n > 0) {
    const std::int64_t run = every > 0 ? std::min(n, every - m_step % every) : n;
    std::string err = advance(run);
    if (!err.empty()) return err;
    n -= run;
    if (every > 0 && m_step % every == 0) reorder();
  }
  return {};
}

std::string System::advance(std::int64_t n) {
#if defined(_OPENMP)
  // Threads pay off only with enough disks per thread (a step must outweigh ~2 barriers)
  // and in a dense packing: while dilute, the one-thread pass (the screened slots' forces
  // scattered) is faster than the threaded one (per-slot results, then the sums; N =
  // 2000: 8.9 against 10.3 ns per particle-step, benchmarks/HISTORY.md). So the threads
  // hand a packing that turned dilute back at a health check, and one thread steps it
  // up to each next one, until it is dense again. Same bits either way.
  if (omp_get_max_threads() > 1 && size() >= kMinDisksThreaded) {
    while (n > 0) {
      const std::int64_t start = m_step;
      const std::int64_t toCheck = kHealthEvery - m_step % kHealthEvery;
      const std::string err = m_serialDense ? runThreaded(n) : runSerial(std::min(n, toCheck));
      if (!err.empty()) return err;
      n -= m_step - start;
    }
    return {};
  }
#endif
  return runSerial(n);
}

std::string System::runSerial(std::int64_t n) {
  StepShared shared(1);
  stepLoop(SerialTeam{}, shared, n);
  return shared.err;
}

std::string System::runThreaded(std::int64_t n) {
#if defined(_OPENMP)
  StepShared shared(omp_get_max_threads());
#pragma omp parallel num_threads(omp_get_max_threads())
  stepLoop(OpenMPTeam{}, shared, n);
  return shared.err;
#else
  return runSerial(n);
#endif
}

void System::Spread::prepare(const Disks& d, const NeighborList& l, int threads) {
  disks = diskBlocks(d.size(), threads);
  d.prepareSpread(D, disks);
  prepareList(l);
}

void System::Spread::fill(const Disks& d, const NeighborList& l, int t) {
  d.spreadBlock(D, disks, t);
  fillList(l, t);
}

void System::Spread::prepareList(const NeighborList& l) {
  slots = l.prepareSpread(list, disks);
  if (list.valid()) results.resize(list);
}

void System::Spread::fillList(const NeighborList& l, int t) {
  l.spreadBlock(list, disks, slots, t);
}

template <class Team>
void System::stepLoop(const Team& team, StepShared& shared, std::int64_t n) {
  // The time loop, once for every team (Team.h); each thread owns a fixed block of disks
  // (and so of list rows and wall pairs). Per step: predict own disks (walls: thread 0) |
  // barrier | (rebuild: a chunk of rows per thread) | forces | barrier | (health check).
  // Forces: one thread runs the one-thread pass (pairForces: the SIMD kernel and the
  // sums in blocks of rows, or the dilute loop); threads the pair slots of their own
  // rows | barrier | the sums of their own disks in the serial order (so the bits of
  // one thread). Verlet joins the integrator's kicks to the sums (Joined); Gear corrects
  // after them. A threaded Verlet steps the spread copies (m_spread: the threads'
  // blocks a page and more apart, ThreadBlocks.h); Gear, whose integrator keeps arrays
  // of its own, and one thread the members.
  constexpr bool one = Team::kOneThread;
  const int t = team.rank(), T = team.size();
  const int N = size();
  const bool spread = !one && !m_integrator.usesGear();
  const StepArrays a =
      spread ? StepArrays{m_spread.D, m_spread.list, m_spread.results} : members();
  NeighborList& list = a.list;
  const Blocks& blocks = m_spread.disks;  // placed by the team's first single()
  if constexpr (!one) {
    team.single([&] {
      if (spread)
        m_spread.prepare(m_disks, m_list, T);
      else
        m_spread.disks = diskBlocks(N, T);
    });
    if (spread) m_spread.fill(m_disks, m_list, t);
    team.barrier();
  }
  // what rebuilds and the health check read: the members' disks (and list), this
  // thread's block of them up to date
  auto collect = [&](bool history) {
    if (!spread) return;
    m_disks.collectStateBlock(m_spread.D, blocks, t);
    if (history) m_list.collectHistoryBlock(m_spread.list, m_spread.slots, t);
  };
  // a block per thread (diskBlocks: blocks start on a cache line of the disks' columns,
  // so no line is written by two threads), in the storage of a
  const int b = one ? 0 : static_cast<int>(spread ? blocks.at[t] : blocks.first[t]);
  const int e = one ? N : static_cast<int>(spread ? blocks.end(t) : blocks.first[t + 1]);
  const std::int64_t base = m_step;
  const Real dt = m_p.dt;
  const bool wet = m_p.bridge.enabled;
  Real maxOverlap = 0;
  std::uint8_t dense = 1;       // threads: SIMD kernel or one pair at a time, by the touching share
  std::uint8_t stuckFirst = 1;  // threads: the kernel's form, by the sliding share
  bool predicted = false;  // this step's predict already ran (in the last step's sums)
  for (std::int64_t s = 0; s < n; ++s) {
    const Real tNext = (base + s + 1) * dt;
    if (!predicted)  // own disks
      shared.disp[t] = m_integrator.predict(a.disks, b, e, list.refX(), list.refY());
    // Every thread finished last step's wall forces before the last barrier, and reads
    // this step's walls through a view taken after the next one.
    if (t == 0) {
      m_walls.placeAt(tNext);
      shared.wallDisp = list.valid() ? list.maxWallDisplacement(m_walls) : 0;
    }
    // What the rebuild decision reads of the list, before the barrier: after it, one
    // thread may already be rebuilding (new skin, new reference positions) while
    // another still decides, and every thread must reach the same decision.
    const bool valid = list.valid();
    const Real skin = m_skin;
    team.barrier();
    const WallView walls = m_walls.view();
    bool rebuild = !valid;
    if (!rebuild) {
      Real maxI = 0;
      for (int u = 0; u < T; ++u) maxI = std::max(maxI, shared.disp[u]);
      rebuild = listNeedsRebuild(std::sqrt(maxI), shared.wallDisp, skin, m_p.bridgeRange);
    }
    if (rebuild) {  // the members' list (histories carried over by pair), then spread
      collect(true);
      team.barrier();
      team.single([&] { startRebuild(base + s, valid, T); });
      m_list.rebuildRows(t);  // a chunk of rows per thread
      team.barrier();
      team.single([&] { m_list.placeChunks(); });
      m_list.copyChunk(t);
      team.barrier();
      team.single([&] {
        endRebuild(base + s);
        if (spread) m_spread.prepareList(m_list);
      });
      if (spread) m_spread.fillList(m_list, t);
      team.barrier();
    }
    // the caller and the health check read whole steps: the last one and every
    // kHealthEvery-th one is not joined to the next step's kick-drift
    const bool whole = ((base + s + 1) % kHealthEvery) == 0 || s + 1 == n;
    const Joined joined = joinedFor(whole);
    Real d2 = 0;
    if constexpr (one) {
      d2 = pairForces(true, joined);
    } else {
      const long entry = list.rowStart[b];  // the global layout
      wet ? pairSlots<true>(a, walls, b, e, true, entry, maxOverlap, dense, stuckFirst)
          : pairSlots<false>(a, walls, b, e, true, entry, maxOverlap, dense, stuckFirst);
      team.barrier();
      // own disks' sums and the integrator's joined part, block by block while the
      // block's columns are in cache: after the barrier no thread reads a position
      constexpr int B = NeighborList::kBlockRows;
      for (int r0 = b; r0 < e; r0 += B) {
        const int r1 = std::min(e, r0 + B);
        gatherRows(r0, r1, a.disks, list, a.slots);
        d2 = std::max(d2, integrateJoined(a, joined, r0, r1));
      }
    }
    if (joined == Joined::None) m_integrator.correct(a.disks, b, e);
    predicted = joined == Joined::KickDrift;
    if (predicted) shared.disp[t] = d2;  // every thread is past this step's rebuild decision
    shared.overlapSeen[t] = maxOverlap;
    shared.denseOf[t] = dense;
    if (whole) {
      team.barrier();
      collect(false);
      team.barrier();
      team.single([&] {
        m_step = base + s + 1;
        shared.done = s + 1;
        for (int u = 0; u < T; ++u)
          m_maxOverlapSeen = std::max(m_maxOverlapSeen, shared.overlapSeen[u]);
        shared.err = health();
        if constexpr (!one) {  // one thread: pairForces chose its path itself
          std::uint8_t anyDense = 0;
          for (int u = 0; u < T; ++u) anyDense |= shared.denseOf[u];
          m_serialDense = anyDense;
          shared.dilute = !anyDense;
        }
      });
      if (!shared.err.empty() || shared.dilute) break;
    }
  }
  collect(true);
  team.single([&] {
    m_step = base + shared.done;
    // observables and contacts() evaluate the state at the end of the step
    m_disks.evaluateAtState();
  });
}

std::string System::health() const {
  // non-finite values over all disks first (the cause an overlap or escape would hide),
  // then the overlap limit, then escapes
  const Disks& D = m_disks;
  const WallParams& W = m_walls.params();
  const Real half = W.enabled ? Real(0.5) * side() : 0;
  for (int i = 0; i < size(); ++i)
    if (diskHealth(D.x[i], D.y[i], D.vx[i], D.vy[i], D.w[i], false, 0, 0, 0) != DiskHealth::Ok)
      return "non-finite position or velocity of disk " + std::to_string(m_order[i]) + " at step " +
             std::to_string(m_step);
  if (m_maxOverlapSeen > m_p.maxOverlap)
    return "an overlap of " + std::to_string(m_maxOverlapSeen) + " d exceeds the limit of " +
           std::to_string(m_p.maxOverlap) + " d (step " + std::to_string(m_step) + ")";
  if (W.enabled)
    for (int i = 0; i < size(); ++i)
      if (diskHealth(D.x[i], D.y[i], D.vx[i], D.vy[i], D.w[i], true, W.cx, W.cy, half) ==
          DiskHealth::Escaped)
        return "disk " + std::to_string(m_order[i]) + " escaped the walls at step " +
               std::to_string(m_step);
  return {};
}

}  // namespace forcechain
