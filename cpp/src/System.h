#pragma once
/// The CPU driver: owns the particle arrays, the walls, the neighbour list with the
/// contact history, and the time loop. Physics comes from the header-only laws.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "forcechain/contact/ContactLaw.h"
#include "forcechain/integrate/Gear5.h"
#include "forcechain/neighbor/CellList.h"
#include "PairKernel.h"

namespace forcechain {

/// SPEC §5: 5-value Gear, 4-value Gear, velocity Verlet.
enum class Integrator { Gear, Gear4, Verlet };

/// The integrator's damping bound on dt * lambda_max (SPEC §5 stability guard).
Real dampingBound(Integrator integrator);
enum class WallMotion { Homothetic, Rigid };

/// Wall disks have diameter 1 (SPEC §3).
constexpr Real kWallRadius = 0.5;

/// Four walls of unit disks (SPEC §3), prescribed motion L(t) = L0 - 2 v_c t.
struct WallParams {
  bool enabled = false;
  WallMotion motion = WallMotion::Homothetic;
  Real L0 = 0;        ///< side at time t0, centre line to centre line [d]
  Real vc = 0;        ///< normal wall speed [d / tau_c]
  Real t0 = 0;        ///< start of the current segment of constant speed [tau_c]
  Real cx = 0, cy = 0;  ///< centre of the square [d]
  Real mass = 1;      ///< wall-disk mass for the reduced mass [m]; +inf allowed
};

struct SystemParams {
  ContactParams contact{};
  BridgeParams bridge{};
  Real bridgeRange = 0;           ///< largest rupture distance s_c of any pair [d]
  Real dt = 0.02;                 ///< [tau_c]
  Integrator integrator = Integrator::Verlet;
  Real gearC0 = Real(19) / 90;
  Real skin = 0.15;               ///< Verlet-list skin [d]; never changes results
  Real maxOverlap = 0.5;          ///< failure threshold on any overlap [d]
  WallParams walls{};
};

/// Every contact of the current state (read-only evaluation), each once.
/// j >= 0: interior disk; j in -1..-4: left, right, bottom, top wall (wallDisk >= 0).
struct ContactList {
  std::int64_t bridges = 0;  ///< pairs joined by a capillary bridge (touching or not)
  Real bridgeEnergy = 0;     ///< their potential energy, sum of bridgeEnergy(s)
  std::vector<int> i, j, wallDisk;
  std::vector<Real> fn, ft, overlap, nx, ny, fx, fy, distance, springEnergy;
  std::vector<Real> mbar;  ///< the pair's reduced mass [m] (wall pairs: with wall_mass)
  size_t size() const { return i.size(); }
};

/// Per-sample observables of SPEC §8 in simulation units (forces m d / tau_c^2).
struct SampleData {
  std::int64_t step;
  Real time, L, rhoInner, rhoCenterline, area;
  Real wallLeft, wallRight, wallBottom, wallTop;
  std::int64_t nContacts, nWallContacts, nRattlers, nBridges;
  Real Z, Zw, fMean;
  Real FStarX, FStarY;
  Real Pi;
  Real PiWalls[4];
  Real stress[3];  ///< xx, xy, yy
  Real principal[2];
  Real tauA, pressureStress;
  Real Ekin, Erot, Eel, Ebridge;
  Real maxOverlap;
  Real dampingNumber;  ///< dt times the bound on the largest damping rate (SPEC §5)
  std::int64_t contactNumberHistogram[13];
  std::int64_t angleHistogram[36];
  std::vector<Real> f;  ///< f_i, shape (N,)
};

/// Everything needed to continue a run bit-identically (checkpoints).
struct SystemState {
  std::int64_t step;
  std::vector<Real> x, y, th, vx, vy, w;
  std::vector<Real> gear;  ///< r1..r4 of x, y, theta: 12 blocks of N (Gear, Gear4 with r4 = 0)
  std::vector<Real> force;  ///< fx, fy, torque: 3 blocks of N (Verlet only)
  // history of touching pairs: interior (j >= 0) and wall (j = wall disk index)
  std::vector<int> histI, histJ, histWall;  ///< histWall: 1 for a wall pair
  std::vector<Real> histXi;                  ///< 2 per entry
  std::vector<std::uint8_t> histFlags;
  // the walls' current constant-speed segment
  Real wallL0 = 0, wallT0 = 0, wallVc = 0;
  std::vector<Real> wallX0, wallY0;
};

/// Wall-disk positions [d] and velocities [d / tau_c] of one step, shape (n_wall,) each.
struct WallView {
  const Real *x, *y, *vx, *vy;
};

class System {
 public:
  /// @param x, y centres [d]; @param d diameters [d]; @param m masses [m]; shape (N,) each.
  System(const SystemParams& params, std::vector<Real> x, std::vector<Real> y,
         std::vector<Real> d, std::vector<Real> m, std::vector<Real> vx,
         std::vector<Real> vy, std::vector<Real> w);

  /// Advance n steps; stops early on numerical failure. Returns "" or the failure reason.
  std::string step(std::int64_t n);

  int size() const { return m_N; }
  std::int64_t stepCount() const { return m_step; }
  Real time() const { return m_step * m_p.dt; }
  const SystemParams& params() const { return m_p; }

  // state access (copies in the bindings)
  const std::vector<Real>& x() const { return m_x; }
  const std::vector<Real>& y() const { return m_y; }
  const std::vector<Real>& theta() const { return m_th; }
  const std::vector<Real>& vx() const { return m_vx; }
  const std::vector<Real>& vy() const { return m_vy; }
  const std::vector<Real>& omega() const { return m_w; }
  const std::vector<Real>& diameters() const { return m_d; }
  const std::vector<Real>& masses() const { return m_m; }
  const std::vector<Real>& forceX() const { return m_fx; }
  const std::vector<Real>& forceY() const { return m_fy; }
  const std::vector<Real>& torque() const { return m_tq; }

  // walls
  /// Side L(t) = L0 - 2 v_c (t - t0) of the current constant-speed segment [d].
  Real sideAt(Real t) const { return m_p.walls.L0 - 2 * m_p.walls.vc * (t - m_p.walls.t0); }
  /// Change the wall speed from now on; the walls continue from where they are.
  void setWallSpeed(Real vc);
  const WallParams& walls() const { return m_p.walls; }
  Real side() const { return sideAt(time()); }
  int wallDiskCount() const { return static_cast<int>(m_wx0.size()); }
  const std::vector<Real>& wallX() const { return m_wx; }
  const std::vector<Real>& wallY() const { return m_wy; }
  const std::vector<int>& wallId() const { return m_wallId; }
  const std::vector<std::uint8_t>& wallMask() const { return m_wallMask; }
  /// Positions [d] and velocities [d / tau_c] of every wall disk at time t.
  void wallKinematics(Real t, std::vector<Real>& wx, std::vector<Real>& wy,
                      std::vector<Real>& wvx, std::vector<Real>& wvy) const;

  ContactList contacts();
  SampleData sample();
  /// Cheap checks for the quasi-static protocol: does the network of touching pairs
  /// span (x or y, walls as in SPEC §8)? Kinetic energy per disk (translation +
  /// rotation) [m d^2 / tau_c^2].
  bool contactNetworkSpans();
  Real kineticEnergyPerDisk() const;
  /// Total force and torque on every disk in the current state, history untouched
  /// (a read-only evaluation; the integrator's stored forces are kept).
  void currentForces(std::vector<Real>& fx, std::vector<Real>& fy, std::vector<Real>& tq);

  SystemState state() const;
  void setState(const SystemState& s);

  /// Interior pairs and wall pairs currently in the Verlet list (for tests).
  void rebuildNeighbors();
  void neighborPairs(std::vector<int>& pi, std::vector<int>& pj, std::vector<int>& wi,
                     std::vector<int>& wj) const;
  std::int64_t rebuildCount() const { return m_rebuilds; }

 private:
  void buildWalls();
  void placeWalls(Real t);
  void maybeRebuild();
  void computeForces(bool advance);
  // Wet: capillary bridges on. A compile-time switch, so dry runs keep the plain law.
  template <bool Wet>
  void forcesSerial(bool advance, Real& maxOverlap);
  // the threaded step's two phases over rows [b, e): per-slot results, then per-disk sums
  template <bool Wet>
  void pairSlots(int b, int e, bool advance, Real& maxOverlap, std::uint8_t& dense);
  template <bool Wet>
  void gatherRows(int b, int e, const WallView& walls, bool advance, Real& maxOverlap);
  std::string stepThreaded(std::int64_t n);
  void predictRange(int b, int e);
  void correctRange(int b, int e);
  bool needsRebuild(Real maxDisplacement) const;
  Real maxDisplacement2(int b, int e) const;
  SlotArrays slotArrays();  // the list's per-slot arrays for the SIMD kernel
  template <bool Wet>
  bool scalarRows(int b, int e, const WallView& walls, bool advance, Real& maxOverlap);
  template <bool Wet>
  void wallForces(int i, const WallView& walls, bool advance, Real& fx, Real& fy, Real& tq,
                  Real& maxOverlap);
  WallView wallView() const { return {m_wx.data(), m_wy.data(), m_wvx.data(), m_wvy.data()}; }
  bool usesGear() const { return m_p.integrator != Integrator::Verlet; }
  void packKinematics();
  void initIntegrator();
  std::string health() const;

  SystemParams m_p;
  int m_N;
  std::int64_t m_step = 0;
  std::int64_t m_rebuilds = 0;
  GearCoefficients m_gc{};

  std::vector<Real> m_x, m_y, m_th, m_vx, m_vy, m_w;
  /// What the pair kernels read, one cache line per disk: position and velocity at the
  /// evaluation point (Gear: predicted values; Verlet: new positions, half-step velocities).
  /// Between public calls it holds the current state: construction, step() and
  /// setState() end with packKinematics(), so read-only evaluations use it as it is.
  struct Kin {
    Real x, y, vx, vy, w, rad;
  };
  std::vector<Kin> m_kin;
  std::vector<Real> m_d, m_rad, m_m, m_invM, m_invI;
  std::vector<Real> m_fx, m_fy, m_tq;
  /// Gear derivatives r1..r4 of x, y, theta: 12 blocks of N (block 4c + k - 1 holds
  /// r_k of coordinate c)
  std::vector<Real> m_gear;

  // walls
  std::vector<Real> m_wx0, m_wy0, m_wx, m_wy, m_wvx, m_wvy;
  std::vector<Real> m_wxSpare, m_wySpare, m_wvxSpare, m_wvySpare;  // placeWalls swaps them in
  std::vector<int> m_wallId;               // -1..-4 as in contacts()
  std::vector<std::uint8_t> m_wallMask;    // WallBit membership (corners in two walls)
  Real m_wallMbarFactor = 0;               // 1/m_w (0 for an infinite wall mass)

  // Verlet list: half list of interior pairs (j > i, ascending) + wall pairs per disk
  std::vector<int> m_rowStart, m_nbr, m_revStart, m_revPair;
  std::vector<int> m_pairI;  // i of each slot
  std::uint8_t m_serialDense = 1;  // one thread: SIMD kernel + gather (1) or scalar loop
  std::vector<Real> m_pairMbar, m_pfx, m_pfy, m_pti, m_ptj, m_pOverlap;
  std::vector<ContactHistory> m_hist;
  std::vector<int> m_wRowStart, m_wNbr;
  std::vector<Real> m_wMbar;
  std::vector<ContactHistory> m_wHist;
  std::vector<Real> m_refX, m_refY, m_wRefX, m_wRefY;
  bool m_listValid = false;
  Real m_maxOverlapSeen = 0;
  CellList m_cells, m_wallCells;
};

}  // namespace forcechain
