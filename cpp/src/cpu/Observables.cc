/// Read-only evaluation of the current state and the per-sample observables (docs/model.md#observables).
#include <algorithm>
#include <cmath>

#include "Observables.h"
#include "System.h"
#include "forcechain/host/UnionFind.h"
#include "forcechain/host/DampingRate.h"
#include "forcechain/host/Percolation.h"
#include "forcechain/host/Stress.h"

namespace forcechain {

namespace {
constexpr Real kPi = 3.14159265358979323846;
constexpr int kMaxContactNumber = 12;  // histogram bins 0..12 (docs/model.md#observables)
constexpr int kAngleBins = 36;         // contact angles folded to [0, pi) (docs/model.md#observables)

/// Elastic energy of a contact's springs (the law's, contactEnergy in ContactLaw.h):
/// overlap x [d], tangential spring xi [d], radii [d].
inline Real springEnergy(const ContactParams& cp, Real x, Vec2 xi, Real radI, Real radJ) {
  return cp.hertz ? contactEnergy<true>(cp, x, xi, radI, radJ)
                  : contactEnergy<false>(cp, x, xi, radI, radJ);
}

/// Kinetic energy of disk i, translation + rotation [m d^2 / tau_c^2].
inline Real diskKineticEnergy(const Disks& D, int i) {
  return Real(0.5) *
         (D.m[i] * (D.vx[i] * D.vx[i] + D.vy[i] * D.vy[i]) + D.w[i] * D.w[i] / D.invI[i]);
}
}  // namespace

namespace {
template <LawForm F>
void listContacts(const SystemParams& P, const Disks& D, const Walls& W, const PairRows& L,
                  const PairHistory& H, const PairConstants& C, ContactList& c) {
  const ContactParams& cp = P.contact;
  auto add = [&](int i, int j, int wallDisk, const Body& bi, const Body& bj, Real mbar,
                 const ContactHistory& h0) {
    ContactHistory h = h0;
    ContactResult r;
    const bool acts = evaluateSlot<F>(cp, P.bridge, bi, bj, mbar, P.dt, false, h, r);
    if (acts && r.fb > 0) {
      ++c.bridges;
      c.bridgeEnergy +=
          bridgeEnergy(P.bridge, bridgeRadius(P.bridge, bi.radius, bj.radius), -r.overlap);
    }
    if (!(acts && r.touching)) return;
    c.mbar.push_back(mbar);
    c.i.push_back(i);
    c.j.push_back(j);
    c.wallDisk.push_back(wallDisk);
    c.fn.push_back(r.fn);
    c.ft.push_back(r.ft);
    c.overlap.push_back(r.overlap);
    c.nx.push_back(r.n.x);
    c.ny.push_back(r.n.y);
    c.fx.push_back(r.forceI.x);
    c.fy.push_back(r.forceI.y);
    c.distance.push_back(bi.radius + bj.radius - r.overlap);
    // elastic energy of the normal and tangential springs
    // xi zero unless touching
    c.springEnergy.push_back(contactEnergy<F.hertz>(cp, r.overlap, h.xi, bi.radius, bj.radius));
    c.lawScale.push_back(lawScale<F.hertz>(r.overlap, bi.radius, bj.radius));
  };
  const WallView wv = W.view();
  for (int i = 0; i < D.size(); ++i) {
    const Body bi{{D.x[i], D.y[i]}, {D.vx[i], D.vy[i]}, D.w[i], D.rad[i]};
    for (int k = L.rowStart[i]; k < L.rowStart[i + 1]; ++k) {
      const int j = L.nbr[k];
      const Body bj{{D.x[j], D.y[j]}, {D.vx[j], D.vy[j]}, D.w[j], D.rad[j]};
      add(i, j, -1, bi, bj, C.pairMbar[k], H.hist[k]);
    }
    for (int k = L.wRowStart[i]; k < L.wRowStart[i + 1]; ++k) {
      const int w = L.wNbr[k];
      const Body bw{{wv.x[w], wv.y[w]}, {wv.vx[w], wv.vy[w]}, 0, kWallRadius};
      add(i, W.id()[w], w, bi, bw, C.wMbar[k], H.wHist[k]);
    }
  }
}
}  // namespace

ContactList System::contactsHere() {
  maybeRebuild();
  ContactList c;
  withLawForm(m_p.contact, m_p.bridge,
              [&]<LawForm F>() { listContacts<F>(m_p, m_disks, m_walls, m_list.pairs(), m_list.history(),
                                              m_list.constants(), c); });
  return c;
}

ContactList System::contacts() {
  ContactList c = contactsHere();
  for (size_t k = 0; k < c.size(); ++k) {
    c.i[k] = m_order[c.i[k]];
    if (c.j[k] >= 0) c.j[k] = m_order[c.j[k]];
  }
  return c;
}

bool System::contactNetworkSpans() { return relaxationState().spans; }

RelaxationState System::relaxationState() {
  // one pass over the list: touching pairs give the contact network (spanning, contact
  // counts for the rattlers) and the elastic energy of their springs
  maybeRebuild();
  const int N = size();
  const Disks& D = m_disks;
  const PairRows& L = m_list.pairs();
  const PairHistory& H = m_list.history();
  const ContactParams& cp = m_p.contact;
  const WallView wv = m_walls.view();
  UnionFind ufx(N + 2), ufy(N + 2);  // virtual nodes N (left / bottom), N + 1 (right / top)
  std::vector<int> contacts(N, 0);
  RelaxationState out;
  auto spring = [&](Real radI, Real radJ, Real r2, const ContactHistory& h) {
    return springEnergy(cp, radI + radJ - std::sqrt(r2), h.xi, radI, radJ);
  };
  auto digest = [&](std::uint64_t a, std::uint64_t b) {  // splitmix64 of the pair
    std::uint64_t z = (a << 32 | b) + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    out.contacts += 1;
    out.contactDigest += z ^ (z >> 31);
  };
  for (int i = 0; i < N; ++i) {
    for (int k = L.rowStart[i]; k < L.rowStart[i + 1]; ++k) {
      const int j = L.nbr[k];
      const Real dx = D.x[i] - D.x[j], dy = D.y[i] - D.y[j], r2 = dx * dx + dy * dy;
      if (!touches(r2, D.rad[i] + D.rad[j])) continue;
      ufx.unite(i, j);
      ufy.unite(i, j);
      ++contacts[i];
      ++contacts[j];
      const int ui = m_order[i], uj = m_order[j];  // the user's indices: a re-ordering keeps the digest
      digest(std::min(ui, uj), std::max(ui, uj));
      out.elasticEnergy += spring(D.rad[i], D.rad[j], r2, H.hist[k]);
    }
    for (int k = L.wRowStart[i]; k < L.wRowStart[i + 1]; ++k) {
      const int w = L.wNbr[k];
      const Real dx = D.x[i] - wv.x[w], dy = D.y[i] - wv.y[w], r2 = dx * dx + dy * dy;
      if (!touches(r2, D.rad[i] + kWallRadius)) continue;
      ++contacts[i];
      digest(m_order[i], N + w);
      out.elasticEnergy += spring(D.rad[i], kWallRadius, r2, H.wHist[k]);
      switch (m_walls.id()[w]) {
        case -1: ufx.unite(i, N); break;
        case -2: ufx.unite(i, N + 1); break;
        case -3: ufy.unite(i, N); break;
        default: ufy.unite(i, N + 1); break;
      }
    }
  }
  out.spans = ufx.connected(N, N + 1) || ufy.connected(N, N + 1);
  for (int i = 0; i < N; ++i)
    if (contacts[i] >= 2) out.kineticEnergy += diskKineticEnergy(D, i);  // not a rattler
  return out;
}

Real System::kineticEnergyPerDisk() const {
  const Disks& D = m_disks;
  Real e = 0;
  for (int i = 0; i < size(); ++i) e += diskKineticEnergy(D, i);
  return size() ? e / size() : 0;
}

PackingGeometry packingGeometry(const Disks& D, const WallParams& W, Real side) {
  const int N = D.size();
  PackingGeometry g;
  for (int i = 0; i < N; ++i) g.diskArea += kPi * D.d[i] * D.d[i] / 4;
  if (W.enabled) {
    g.L = side;
    g.area = (g.L - 1) * (g.L - 1);  // inner area, docs/model.md#walls
    g.rhoCenterline = g.diskArea / (g.L * g.L);
    // wall centre lines: c -/+ L/2 for both motions (a rigid wall's ends cross the
    // corners, but its centre line is where the homothetic wall's is)
    const Real h = Real(0.5) * g.L;
    g.walls = {W.cx - h, W.cx + h, W.cy - h, W.cy + h};
  } else {
    // no walls: the area is the bounding box of the disks (docs/model.md, "Observables")
    Real xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (int i = 0; i < N; ++i) {
      xmin = std::min(xmin, D.x[i] - D.rad[i]);
      xmax = std::max(xmax, D.x[i] + D.rad[i]);
      ymin = std::min(ymin, D.y[i] - D.rad[i]);
      ymax = std::max(ymax, D.y[i] + D.rad[i]);
    }
    g.area = N ? (xmax - xmin) * (ymax - ymin) : 0;
    g.L = g.rhoCenterline = std::nan("");
    g.walls.assign(4, std::nan(""));
  }
  return g;
}

ContactCounts contactCounts(const ContactList& c, int N) {
  ContactCounts n;
  std::vector<int> interior(N, 0), all(N, 0);
  for (size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    ++all[i];
    if (j >= 0) {
      ++all[j];
      ++interior[i];
      ++interior[j];
      ++n.interior;
    } else {
      ++n.wall;
    }
  }
  n.histogram.assign(kMaxContactNumber + 1, 0);
  for (int i = 0; i < N; ++i) {
    n.histogram[std::min(interior[i], kMaxContactNumber)] += 1;
    if (all[i] < 2) ++n.rattlers;
  }
  return n;
}

DiskForces diskForces(const ContactList& c, int N) {
  DiskForces out;
  out.f.assign(N, 0);
  for (size_t k = 0; k < c.size(); ++k) {
    const Real fnAbs = std::fabs(c.fn[k]);
    out.f[c.i[k]] += fnAbs;
    if (c.j[k] >= 0) out.f[c.j[k]] += fnAbs;
  }
  Real sum = 0;
  for (int i = 0; i < N; ++i) sum += out.f[i];
  out.mean = N ? sum / N : 0;
  return out;
}

Thresholds forceThresholds(const ContactList& c, const DiskForces& f, int N) {
  std::vector<int> ci, cj;
  std::vector<std::uint8_t> touch(N, 0);
  for (size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    if (j >= 0) {
      ci.push_back(i);
      cj.push_back(j);
    } else {
      touch[i] |= static_cast<std::uint8_t>(1u << (-j - 1));  // -1..-4 -> L, R, B, T
    }
  }
  return percolationThresholds(f.f, ci, cj, touch, f.mean);
}

std::vector<Real> wallPressures(const ContactList& c, const Walls& walls, Real innerLength) {
  Real piW[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < c.size(); ++k) {
    if (c.j[k] >= 0) continue;
    // force on the wall disk is -F_i; its outward wall-normal component, per wall the
    // disk belongs to (corner disks to two walls)
    const std::uint8_t mask = walls.mask()[c.wallDisk[k]];
    if (mask & kLeft) piW[0] += c.fx[k];
    if (mask & kRight) piW[1] -= c.fx[k];
    if (mask & kBottom) piW[2] += c.fy[k];
    if (mask & kTop) piW[3] -= c.fy[k];
  }
  std::vector<Real> out(4);
  for (int w = 0; w < 4; ++w) out[w] = piW[w] / innerLength;
  return out;
}

StressSummary contactStress(const ContactList& c, Real area) {
  StressAccumulator stress;
  for (size_t k = 0; k < c.size(); ++k)
    if (c.j[k] >= 0) stress.add(c.fx[k], c.fy[k], c.nx[k], c.ny[k], c.distance[k]);
  return stress.summary(area);
}

std::vector<Real> angleHistogram(const ContactList& c) {
  std::vector<Real> h(kAngleBins, 0);
  for (size_t k = 0; k < c.size(); ++k) {
    if (c.j[k] < 0) continue;
    Real phi = std::atan2(c.ny[k], c.nx[k]);
    if (phi < 0) phi += kPi;
    const int bin = static_cast<int>(phi / (kPi / kAngleBins));
    h[std::clamp(bin, 0, kAngleBins - 1)] += 1;
  }
  return h;
}

Energies energies(const ContactList& c, const Disks& D) {
  Energies e;
  for (size_t k = 0; k < c.size(); ++k) e.elastic += c.springEnergy[k];
  for (int i = 0; i < D.size(); ++i) {
    e.kinetic += Real(0.5) * D.m[i] * (D.vx[i] * D.vx[i] + D.vy[i] * D.vy[i]);
    e.rotational += Real(0.5) / D.invI[i] * D.w[i] * D.w[i];
  }
  return e;
}

Real maxOverlap(const ContactList& c) {
  Real m = 0;
  for (size_t k = 0; k < c.size(); ++k) m = std::max(m, c.overlap[k]);
  return m;
}

Real dampingNumber(const ContactList& c, const Disks& D, const ContactParams& cp, Real dt,
                   Real drag) {
  // Inertial: the dashpots' forms (mbar gamma), dt lambda_max(M^-1/2 C M^-1/2). Overdamped
  // (drag > 0): the springs' forms (k_n, k_t, the same geometry), dt lambda_max(M^-1 K) / b,
  // explicit Euler's stability number (forcechain/integrate/Overdamped.h).
  const bool springs = drag > 0;
  std::vector<DampingForm> forms;
  forms.reserve(c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    const int i = c.i[k], j = c.j[k];
    const int jj = j >= 0 ? j : i;  // wall pairs: j's entries are unused
    const Real scale = springs ? c.lawScale[k] : c.lawScale[k] * c.mbar[k];
    forms.push_back(dampingForm(i, j, c.nx[k], c.ny[k], leverArm(cp, D.rad[i], c.overlap[k]),
                                leverArm(cp, D.rad[jj], c.overlap[k]), D.m[i], 1 / D.invI[i],
                                D.m[jj], 1 / D.invI[jj], scale, springs ? cp.kn : cp.gammaN,
                                springs ? cp.kt : cp.gammaT));
  }
  const Real rate = largestDampingRate(forms, D.size());
  return springs ? dt * rate / drag : dt * rate;
}

Real System::wallPressure() {
  if (!m_walls.params().enabled) return std::nan("");
  // the contacts only: the box's side is the walls' (packingGeometry's L)
  return meanPressure(wallPressures(contactsHere(), m_walls, side() - 1));
}

SampleData System::sample() {
  // Names, units and meanings: the table in src/forcechain/observables.py (forces here in
  // m d / tau_c^2; Python converts them to m g). One function per quantity (Observables.h).
  const ContactList c = contactsHere();
  const Disks& D = m_disks;
  const int N = size();
  PackingGeometry g = packingGeometry(D, m_walls.params(), side());
  const ContactCounts n = contactCounts(c, N);
  const DiskForces f = diskForces(c, N);
  const Thresholds th = forceThresholds(c, f, N);
  std::vector<Real> piWalls =
      wallPressures(c, m_walls, m_walls.params().enabled ? g.L - 1 : std::nan(""));
  const StressSummary ss = contactStress(c, g.area);
  const Energies e = energies(c, D);

  SampleData out;
  out.put("step", static_cast<Real>(m_step));
  out.put("t", time());
  out.put("L", g.L);
  out.put("area", g.area);
  out.put("rho_inner", g.diskArea / g.area);
  out.put("rho_centerline", g.rhoCenterline);
  out.put("walls", std::move(g.walls));
  out.put("n_contacts", static_cast<Real>(n.interior));
  out.put("n_wall_contacts", static_cast<Real>(n.wall));
  out.put("n_rattlers", static_cast<Real>(n.rattlers));
  out.put("n_bridges", static_cast<Real>(c.bridges));
  out.put("Z", N ? 2.0 * n.interior / N : 0);
  out.put("Z_w", N ? (2.0 * n.interior + n.wall) / N : 0);
  out.put("contact_number_histogram", n.histogram);
  out.put("f_mean", f.mean);
  out.put("F_star_x", th.x);
  out.put("F_star_y", th.y);
  out.put("Pi", meanPressure(piWalls));
  out.put("Pi_walls", std::move(piWalls));
  out.put("stress", std::vector<Real>{ss.sigma[0], ss.sigma[1], ss.sigma[2]});
  out.put("principal_stress", std::vector<Real>{ss.s1, ss.s2});
  out.put("tau_a", ss.anisotropy);
  out.put("pressure_stress", ss.pressure);
  out.put("angle_histogram", angleHistogram(c));
  out.put("E_kin", e.kinetic);
  out.put("E_rot", e.rotational);
  out.put("E_el", e.elastic);
  out.put("E_bridge", c.bridgeEnergy);
  out.put("max_overlap", maxOverlap(c));
  out.put("damping_number",
          dampingNumber(c, D, m_p.contact, m_p.dt,
                        m_p.integrator == Integrator::Overdamped ? m_p.drag : Real(0)));
  out.put("f", userOrder(f.f));
  return out;
}

}  // namespace forcechain
