#pragma once
/// The interior disks of the CPU driver: state, properties, forces, and the view of
/// them the pair loops read.
#include <vector>

#include "Column.h"
#include "NeighborList.h"
#include "forcechain/contact/Contact.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// What the pair loops read of the disks, as columns (shape (N,) each): position [d],
/// velocity [d / tau_c] and angular velocity [1 / tau_c] at the evaluation point (Gear:
/// predicted values; Verlet: new positions, half-step velocities), radius [d]. Views of
/// the state itself, except Gear's velocities: no copy per step (packing a record per
/// disk was 7.5 % of the dense step).
struct KinView {
  const Real *x, *y, *vx, *vy, *w, *rad;
  Body body(int i) const { return Body{{x[i], y[i]}, {vx[i], vy[i]}, w[i], rad[i]}; }
};

struct Disks {
  Disks() = default;
  /// @param x, y centres [d]; @param d diameters [d]; @param m masses [m]; velocities
  /// [d / tau_c]; @param w angular velocities [1 / tau_c]; shape (N,) each.
  Disks(std::vector<Real> x, std::vector<Real> y, std::vector<Real> d, std::vector<Real> m,
        std::vector<Real> vx, std::vector<Real> vy, std::vector<Real> w);

  int size() const { return static_cast<int>(x.size()); }
  /// Keep the evaluation point's velocities apart from the state's (Gear: its predictor
  /// writes r1 / dt into ev*; evaluateAtState puts the state's own there).
  void separateEvaluationVelocities(bool on);
  /// The evaluation point becomes the current state (read-only evaluations): Gear copies
  /// the state's velocities into ev*; Verlet has nothing to do.
  void evaluateAtState();
  /// What the pair loops read (valid until the arrays are reassigned).
  KinView kin() const {
    return separate ? KinView{x.data(), y.data(), evx.data(), evy.data(), ew.data(), rad.data()}
                    : KinView{x.data(), y.data(), vx.data(), vy.data(), w.data(), rad.data()};
  }
  DiskView view() const { return {x.data(), y.data(), rad.data(), m.data(), invM.data(), size()}; }

  Column<Real> x, y, th, vx, vy, w;  ///< state
  Column<Real> d, rad, m, invM, invI;  ///< diameter, radius [d], mass [m], 1/m, 1/I
  Column<Real> fx, fy, tq;  ///< total force [m d / tau_c^2] and torque [m d^2 / tau_c^2]
  /// Gear: velocity [d / tau_c] and angular velocity [1 / tau_c] at the evaluation
  /// point, shape (N,) each; empty otherwise
  Column<Real> evx, evy, ew;
  bool separate = false;  ///< whether kin() reads ev* (Gear)

  /// Every column follows its disk to a new place: place p gets the disk at @p from[p]
  /// (a permutation, shape (N,)).
  void permute(const std::vector<int>& from);

  /// These disks in @p blocks (ThreadBlocks.h), every column but Gear's ev* (the
  /// threaded step's Verlet storage): prepareSpread sizes @p out's columns (one thread),
  /// spreadBlock copies block @p t (any thread each, at once).
  void prepareSpread(Disks& out, const Blocks& blocks) const;
  void spreadBlock(Disks& out, const Blocks& blocks, int t) const;
  /// The state (positions, angles, velocities, forces) of block @p t of @p spread back
  /// into these.
  void collectStateBlock(const Disks& spread, const Blocks& blocks, int t);
};

}  // namespace forcechain
