#pragma once
/// The per-sample observables of docs/model.md#observables, one function per quantity
/// (freud-style), each reading the current contacts (a ContactList, each contact once)
/// and the disks, never writing. System::sample() calls each in turn and names the
/// results (the table is src/forcechain/observables.py). Forces in m d / tau_c^2,
/// energies in m d^2 / tau_c^2, lengths in d. Every sum runs in the contacts' order
/// (then the disks'), as the one loop they replace did: the same bits.
#include <cstdint>
#include <vector>

#include "Disks.h"
#include "Walls.h"
#include "driver/Driver.h"
#include "forcechain/contact/Contact.h"
#include "forcechain/host/Percolation.h"
#include "forcechain/host/Stress.h"

namespace forcechain {

/// The box and the packing fraction's parts (docs/model.md#packing-fraction).
struct PackingGeometry {
  Real diskArea = 0;       ///< sum pi d_i^2 / 4 [d^2]
  Real L = 0;              ///< wall side, centre line to centre line [d] (NaN: no walls)
  Real area = 0;           ///< inner area (L - 1)^2, or the disks' bounding box [d^2]
  Real rhoCenterline = 0;  ///< diskArea / L^2 (NaN: no walls)
  std::vector<Real> walls; ///< the walls' centre lines: left, right, bottom, top [d]
};
/// @param side the walls' side now [d] (unused without walls)
PackingGeometry packingGeometry(const Disks& D, const WallParams& W, Real side);

/// Contact counts (docs/model.md#observables): interior contacts, wall contacts,
/// rattlers (fewer than two contacts, walls included), the histogram of interior contact
/// numbers 0..12 (12: 12 or more).
struct ContactCounts {
  std::int64_t interior = 0, wall = 0, rattlers = 0;
  std::vector<Real> histogram;
};
ContactCounts contactCounts(const ContactList& c, int N);

/// f_i = sum of |F_n| over disk i's contacts, walls included, shape (N,); and its mean.
struct DiskForces {
  std::vector<Real> f;
  Real mean = 0;
};
DiskForces diskForces(const ContactList& c, int N);

/// The exact force-percolation thresholds (F*_x, F*_y) in units of f's mean.
Thresholds forceThresholds(const ContactList& c, const DiskForces& f, int N);

/// Pressure on each wall, left, right, bottom, top [m / tau_c^2]: the outward
/// wall-normal force of its disks' contacts over the inner length L - 1 (corner disks
/// count for both their walls).
std::vector<Real> wallPressures(const ContactList& c, const Walls& walls, Real innerLength);
/// Their mean, the sample's "Pi" [m / tau_c^2].
inline Real meanPressure(const std::vector<Real>& walls) {
  return Real(0.25) * (walls[0] + walls[1] + walls[2] + walls[3]);
}

/// The contact stress tensor over @p area [d^2] and its principal values.
StressSummary contactStress(const ContactList& c, Real area);

/// Interior contact normals' angles folded to [0, pi), 36 bins.
std::vector<Real> angleHistogram(const ContactList& c);

/// Kinetic energies of translation and rotation, and the springs' elastic energy.
struct Energies {
  Real kinetic = 0, rotational = 0, elastic = 0;
};
Energies energies(const ContactList& c, const Disks& D);

/// The largest overlap of any contact [d] (0 without contacts).
Real maxOverlap(const ContactList& c);

/// dt times the largest damping rate of the contacts' linearised dashpots
/// (host/DampingRate.h), the law's lever arms and scale per contact.
/// @param drag overdamped dynamics' drag rate b [1 / tau_c], or 0 for inertial dynamics
/// (then the dashpots' damping number dt lambda_max; else dt lambda_max(M^-1 K) / b).
Real dampingNumber(const ContactList& c, const Disks& D, const ContactParams& cp, Real dt,
                   Real drag = 0);

}  // namespace forcechain
