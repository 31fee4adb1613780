#pragma once
/// docs/model.md#time-integration time integration over disk ranges: 5-value Gear, 4-value Gear (the 5-value
/// loops with r4 = 0), velocity Verlet. Each range loop is compiled per instruction set.
#include <vector>

#include "Disks.h"
#include "driver/Driver.h"
#include "forcechain/integrate/Gear5.h"

namespace forcechain {

/// docs/model.md#time-integration: 5-value Gear, 4-value Gear, velocity Verlet; and the
/// first-order scheme of overdamped dynamics (docs/model.md#overdamped-dynamics).
enum class Integrator { Gear, Gear4, Verlet, Overdamped };

/// The integrator's damping bound on dt * lambda_max (docs/model.md#time-integration stability guard).
Real dampingBound(Integrator integrator);

class TimeIntegrator {
 public:
  TimeIntegrator() = default;
  /// @param drag the drag rate b [1 / tau_c] of overdamped dynamics (unused otherwise)
  TimeIntegrator(Integrator kind, Real dt, Real gearC0, int n, Real drag = 0);

  Integrator kind() const { return m_kind; }
  bool usesGear() const { return m_kind == Integrator::Gear || m_kind == Integrator::Gear4; }
  bool overdamped() const { return m_kind == Integrator::Overdamped; }

  /// Start from the disks' positions, velocities and current forces (as at the start of
  /// a run: Gear r1 = v dt, r2 = a dt^2/2, r3 = r4 = 0; Verlet keeps the forces).
  /// Overdamped: the velocities v = F / (b m) of the current forces.
  void start(Disks& disks);
  /// Gear: predict (positions in the state, velocities r1 / dt into the disks' ev*);
  /// Verlet: kick and drift; overdamped: drift with the velocities of the last forces. Returns the largest squared displacement of disks [b, e)
  /// from (refX, refY) [d^2] (the list's build positions, for its rebuild test; 0 if
  /// refX is null).
  Real predict(Disks& disks, int b, int e, const Real* refX, const Real* refY);
  /// Gear: correct (and write the velocities); Verlet: the second half kick;
  /// overdamped: the velocities v = F / (b m) of the new forces.
  void correct(Disks& disks, int b, int e);
  /// correct() of one step then predict() of the next, as one pass where the scheme
  /// allows (Verlet: nothing reads the velocities between its two half kicks); the same
  /// bits as the two calls. Returns predict()'s displacement.
  Real correctAndPredict(Disks& disks, int b, int e, const Real* refX, const Real* refY);
  /// The disks' velocities changed from outside (Gear: r1 = v dt follows).
  void velocitiesChanged(const Disks& disks);

  /// Put the integrator's arrays into a state (checkpoints) and take them back. A state
  /// without them (another integrator's) restarts this one with start().
  void save(const Disks& disks, SystemState& s) const;
  /// Returns false when @p s lacks this integrator's arrays: the caller then computes
  /// the current forces and calls start().
  bool load(const SystemState& s, Disks& disks);

 private:
  Real* gear(int coordinate, int k) { return m_gear.data() + (4 * coordinate + k - 1) * m_n; }
  const Real* gear(int coordinate, int k) const {
    return m_gear.data() + (4 * coordinate + k - 1) * m_n;
  }
  Integrator m_kind = Integrator::Verlet;
  Real m_dt = 0;
  Real m_invDrag = 0;  ///< 1 / b [tau_c] (overdamped)
  size_t m_n = 0;
  GearCoefficients m_gc{};
  Column<Real> m_gear;  ///< r_k of coordinate c (x, y, theta) in block 4c + k - 1
};

}  // namespace forcechain
