#include "Integrators.h"

#include <algorithm>

#include "Multiversion.h"
#include "NeighborList.h"
#include "forcechain/integrate/Overdamped.h"
#include "forcechain/integrate/VelocityVerlet.h"

namespace forcechain {

namespace {

/// Gear predictor over disks [b, e) of one coordinate (restrict: vectorisable).
FC_INLINE void gearPredictRangeBody(int b, int e, Real* __restrict r0, Real* __restrict r1,
                                    Real* __restrict r2, Real* __restrict r3,
                                    const Real* __restrict r4) {
  for (int i = b; i < e; ++i) gearPredict(r0[i], r1[i], r2[i], r3[i], r4[i]);
}
FC_MULTIVERSION(void, gearPredictRange,
                (int b, int e, Real* __restrict r0, Real* __restrict r1, Real* __restrict r2,
                 Real* __restrict r3, const Real* __restrict r4),
                (b, e, r0, r1, r2, r3, r4))

/// Gear corrector over disks [b, e) of one coordinate; also writes the velocity.
FC_INLINE void gearCorrectRangeBody(int b, int e, const GearCoefficients& c, Real halfDt2,
                                    Real invDt, const Real* __restrict force,
                                    const Real* __restrict invMass, Real* __restrict r0,
                                    Real* __restrict r1, Real* __restrict r2,
                                    Real* __restrict r3, Real* __restrict r4,
                                    Real* __restrict v) {
  for (int i = b; i < e; ++i) {
    gearCorrect(c, force[i] * invMass[i], halfDt2, r0[i], r1[i], r2[i], r3[i], r4[i]);
    v[i] = r1[i] * invDt;
  }
}
FC_MULTIVERSION(void, gearCorrectRange,
                (int b, int e, const GearCoefficients& c, Real halfDt2, Real invDt,
                 const Real* __restrict force, const Real* __restrict invMass,
                 Real* __restrict r0, Real* __restrict r1, Real* __restrict r2,
                 Real* __restrict r3, Real* __restrict r4, Real* __restrict v),
                (b, e, c, halfDt2, invDt, force, invMass, r0, r1, r2, r3, r4, v))

FC_INLINE void verletKickDriftRangeBody(int b, int e, Real dt, const Real* __restrict force,
                                        const Real* __restrict invMass, Real* __restrict q,
                                        Real* __restrict v) {
  for (int i = b; i < e; ++i) verletKickDrift(q[i], v[i], force[i] * invMass[i], dt);
}
FC_MULTIVERSION(void, verletKickDriftRange,
                (int b, int e, Real dt, const Real* __restrict force,
                 const Real* __restrict invMass, Real* __restrict q, Real* __restrict v),
                (b, e, dt, force, invMass, q, v))

/// Verlet's second half kick of one step and the kick and drift of the next, in one pass
/// over disks [b, e) (the forces do not change between them, so these are the operations
/// of verletKickRange then verletKickDriftRange: the same bits, one pass fewer over the
/// velocities, forces and masses). In blocks, each block's largest squared displacement
/// from (refX, refY) taken while its positions are in L1 (the list's rebuild test; 0 if
/// refX is null).
FC_INLINE Real verletKickKickDriftRangeBody(int b, int e, Real dt, const Real* const* force,
                                            const Real* const* invMass, Real* const* q,
                                            Real* const* v, const Real* refX,
                                            const Real* refY) {
  constexpr int kBlock = 512;  // disks per block: 13 columns of it stay in L1
  Real d2 = 0;
  for (int bb = b; bb < e; bb += kBlock) {
    const int be = std::min(e, bb + kBlock);
    for (int c = 0; c < 3; ++c) {
      const Real* __restrict f = force[c];
      const Real* __restrict inv = invMass[c];
      Real* __restrict qc = q[c];
      Real* __restrict vc = v[c];
      for (int i = bb; i < be; ++i) {
        const Real a = f[i] * inv[i];
        verletKick(vc[i], a, dt);
        verletKickDrift(qc[i], vc[i], a, dt);
      }
    }
    if (refX) d2 = std::max(d2, maxSquaredDisplacementBody(bb, be, q[0], q[1], refX, refY));
  }
  return d2;
}
FC_MULTIVERSION(Real, verletKickKickDriftRange,
                (int b, int e, Real dt, const Real* const* force, const Real* const* invMass,
                 Real* const* q, Real* const* v, const Real* refX, const Real* refY),
                (b, e, dt, force, invMass, q, v, refX, refY))

/// Overdamped: v = F / (b m) over disks [b, e) (the correct step).
FC_INLINE void overdampedVelocityRangeBody(int b, int e, Real invDrag,
                                           const Real* __restrict force,
                                           const Real* __restrict invMass,
                                           Real* __restrict v) {
  for (int i = b; i < e; ++i) v[i] = overdampedVelocity(force[i], invMass[i], invDrag);
}
FC_MULTIVERSION(void, overdampedVelocityRange,
                (int b, int e, Real invDrag, const Real* __restrict force,
                 const Real* __restrict invMass, Real* __restrict v),
                (b, e, invDrag, force, invMass, v))

/// Overdamped: q += dt v over disks [b, e) (the predict step).
FC_INLINE void overdampedDriftRangeBody(int b, int e, Real dt, const Real* __restrict v,
                                        Real* __restrict q) {
  for (int i = b; i < e; ++i) overdampedDrift(q[i], v[i], dt);
}
FC_MULTIVERSION(void, overdampedDriftRange,
                (int b, int e, Real dt, const Real* __restrict v, Real* __restrict q),
                (b, e, dt, v, q))

/// out = v * scale over disks [b, e).
FC_INLINE void scaleRangeBody(int b, int e, Real scale, const Real* __restrict v,
                              Real* __restrict out) {
  for (int i = b; i < e; ++i) out[i] = v[i] * scale;
}
FC_MULTIVERSION(void, scaleRange,
                (int b, int e, Real scale, const Real* __restrict v, Real* __restrict out),
                (b, e, scale, v, out))

FC_INLINE void verletKickRangeBody(int b, int e, Real dt, const Real* __restrict force,
                                   const Real* __restrict invMass, Real* __restrict v) {
  for (int i = b; i < e; ++i) verletKick(v[i], force[i] * invMass[i], dt);
}
FC_MULTIVERSION(void, verletKickRange,
                (int b, int e, Real dt, const Real* __restrict force,
                 const Real* __restrict invMass, Real* __restrict v),
                (b, e, dt, force, invMass, v))

/// The columns a step reads and writes, per coordinate (x, y, angle), each shape (N,):
/// positions [d] (angle [rad]), velocities [d / tau_c] ([1 / tau_c]), forces
/// [m d / tau_c^2] (torque [m d^2 / tau_c^2]), inverse masses [1 / m] (inverse moment of
/// inertia [1 / (m d^2)]).
struct StepColumns {
  Real* q[3];
  Real* v[3];
  const Real* a[3];
  const Real* inv[3];
  explicit StepColumns(Disks& D)
      : q{D.x.data(), D.y.data(), D.th.data()},
        v{D.vx.data(), D.vy.data(), D.w.data()},
        a{D.fx.data(), D.fy.data(), D.tq.data()},
        inv{D.invM.data(), D.invM.data(), D.invI.data()} {}
};

}  // namespace

Real dampingBound(Integrator integrator) {
  switch (integrator) {
    case Integrator::Gear: return kGear5DampingBound;
    case Integrator::Gear4: return kGear4DampingBound;
    case Integrator::Overdamped: return kOverdampedBound;
    default: return kVerletDampingBound;
  }
}

TimeIntegrator::TimeIntegrator(Integrator kind, Real dt, Real gearC0, int n, Real drag)
    : m_kind(kind),
      m_dt(dt),
      m_invDrag(drag > 0 ? 1 / drag : 0),
      m_n(static_cast<size_t>(n)),
      m_gc(kind == Integrator::Gear4 ? gear4Coefficients() : gearCoefficients(gearC0)) {
  if (usesGear()) m_gear.assign(12 * m_n, 0);
}

void TimeIntegrator::start(Disks& D) {
  if (overdamped()) {  // the velocities are the forces' (a start's own are not used)
    correct(D, 0, D.size());
    return;
  }
  if (!usesGear()) return;  // Verlet's state is the forces, already there
  velocitiesChanged(D);  // r1 = v dt
  const Real h2 = Real(0.5) * m_dt * m_dt;
  const Real* a[3] = {D.fx.data(), D.fy.data(), D.tq.data()};
  const Real* inv[3] = {D.invM.data(), D.invM.data(), D.invI.data()};
  for (int c = 0; c < 3; ++c) {
    Real* r2 = gear(c, 2);
    for (size_t i = 0; i < m_n; ++i) r2[i] = a[c][i] * inv[c][i] * h2;
    std::fill_n(gear(c, 3), m_n, Real(0));
    std::fill_n(gear(c, 4), m_n, Real(0));
  }
}

void TimeIntegrator::velocitiesChanged(const Disks& D) {
  if (!usesGear()) return;
  const Real* v[3] = {D.vx.data(), D.vy.data(), D.w.data()};
  for (int c = 0; c < 3; ++c) {
    Real* r1 = gear(c, 1);
    for (size_t i = 0; i < m_n; ++i) r1[i] = v[c][i] * m_dt;
  }
}

Real TimeIntegrator::predict(Disks& D, int b, int e, const Real* refX, const Real* refY) {
  const Real dt = m_dt;
  const StepColumns C(D);
  if (usesGear()) {
    // one coordinate at a time over contiguous arrays: these loops vectorise; the forces
    // see the predicted positions (r0 is the state's) and velocities r1 / dt
    Real* G = m_gear.data();
    const size_t N = m_n;
    Real* ev[3] = {D.evx.data(), D.evy.data(), D.ew.data()};
    for (int c = 0; c < 3; ++c) {
      Real* g = G + 4 * c * N;
      gearPredictRange(b, e, C.q[c], g, g + N, g + 2 * N, g + 3 * N);
      scaleRange(b, e, 1 / dt, g, ev[c]);
    }
  } else if (overdamped()) {
    for (int c = 0; c < 3; ++c) overdampedDriftRange(b, e, dt, C.v[c], C.q[c]);
  } else {  // the forces see the state itself
    for (int c = 0; c < 3; ++c)
      verletKickDriftRange(b, e, dt, C.a[c], C.inv[c], C.q[c], C.v[c]);
  }
  return refX ? maxSquaredDisplacement(b, e, C.q[0], C.q[1], refX, refY) : 0;
}

Real TimeIntegrator::correctAndPredict(Disks& D, int b, int e, const Real* refX,
                                       const Real* refY) {
  if (usesGear() || overdamped()) {
    correct(D, b, e);
    return predict(D, b, e, refX, refY);
  }
  const StepColumns C(D);
  return verletKickKickDriftRange(b, e, m_dt, C.a, C.inv, C.q, C.v, refX, refY);
}

void TimeIntegrator::correct(Disks& D, int b, int e) {
  const Real dt = m_dt, invDt = 1 / dt, h2 = Real(0.5) * dt * dt;
  const StepColumns C(D);
  if (usesGear()) {
    for (int c = 0; c < 3; ++c)
      gearCorrectRange(b, e, m_gc, h2, invDt, C.a[c], C.inv[c], C.q[c], gear(c, 1),
                       gear(c, 2), gear(c, 3), gear(c, 4), C.v[c]);
  } else if (overdamped()) {
    for (int c = 0; c < 3; ++c) overdampedVelocityRange(b, e, m_invDrag, C.a[c], C.inv[c], C.v[c]);
  } else {
    for (int c = 0; c < 3; ++c) verletKickRange(b, e, dt, C.a[c], C.inv[c], C.v[c]);
  }
}

void TimeIntegrator::save(const Disks& D, SystemState& s) const {
  if (usesGear()) {
    s.gear.assign(m_gear.begin(), m_gear.end());  // checkpoint layout: 12 blocks of N
  } else {
    s.force.assign(D.fx.begin(), D.fx.end());
    s.force.insert(s.force.end(), D.fy.begin(), D.fy.end());
    s.force.insert(s.force.end(), D.tq.begin(), D.tq.end());
  }
}

bool TimeIntegrator::load(const SystemState& s, Disks& D) {
  const size_t N = m_n;
  if (usesGear()) {
    if (s.gear.size() != 12 * N) return false;
    m_gear.assign(s.gear.begin(), s.gear.end());
    if (m_kind == Integrator::Gear4)  // the 4-value scheme keeps r4 = 0
      for (int c = 0; c < 3; ++c) std::fill_n(gear(c, 4), N, Real(0));
  } else {
    if (s.force.size() != 3 * N) return false;
    D.fx.assign(s.force.begin(), s.force.begin() + N);
    D.fy.assign(s.force.begin() + N, s.force.begin() + 2 * N);
    D.tq.assign(s.force.begin() + 2 * N, s.force.end());
  }
  return true;
}

}  // namespace forcechain
