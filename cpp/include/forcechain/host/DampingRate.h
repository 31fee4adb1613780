#pragma once
/// The damping number of docs/model.md#time-integration: dt times the largest damping rate of the packing's
/// linearised motion given its current contacts.
///
/// The dashpots give a damping matrix C on the 3N velocities (v_x, v_y, omega of every
/// disk): contact c adds mbar (gamma_n b_n b_n^T + gamma_t b_t b_t^T), where b_n . u and
/// b_t . u are the contact's normal and tangential relative velocities (docs/model.md#contact-law) as
/// linear forms of the velocities u. The damping rates are the eigenvalues of
/// A = M^-1/2 C M^-1/2 (M: masses and moments of inertia). lambda_max is found by
/// Lanczos iteration on A, a product with A costing one pass over the contacts.
/// Sticking contacts are assumed: the Coulomb cap and the normal clip only lower the
/// response. Derivation: docs/model.md ("Damping number"); tests:
/// tests/unit/test_damping.py (against NumPy's eigenvalues of the assembled matrix).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "forcechain/core/Real.h"

namespace forcechain {

/// One contact's two mass-weighted forms, b M^-1/2, on the disks i and j (j < 0: a wall
/// disk, which moves as prescribed and has no degrees of freedom).
struct DampingForm {
  int i, j;
  Real wn, wt;           ///< mbar gamma_n, mbar gamma_t [m / tau_c]
  Real nI[2], tI[3];     ///< on (v_x, v_y) and (v_x, v_y, omega) of i
  Real nJ[2], tJ[3];     ///< the same on j
};

/// @param nx, ny normal from j to i; @param ai, aj lever arms [d]; @param mi, Ii, mj, Ij
/// masses [m] and moments of inertia [m d^2]; @param mbar reduced mass [m].
inline DampingForm dampingForm(int i, int j, Real nx, Real ny, Real ai, Real aj, Real mi,
                               Real Ii, Real mj, Real Ij, Real mbar, Real gammaN,
                               Real gammaT) {
  // v_n = (v_i - v_j) . n; v_t = (v_i - v_j) . t - a_i omega_i - a_j omega_j, t = (-n_y, n_x)
  const Real si = 1 / std::sqrt(mi), ri = 1 / std::sqrt(Ii);
  DampingForm f{i, j, mbar * gammaN, mbar * gammaT, {nx * si, ny * si},
                {-ny * si, nx * si, -ai * ri}, {0, 0}, {0, 0, 0}};
  if (j >= 0) {
    const Real sj = 1 / std::sqrt(mj), rj = 1 / std::sqrt(Ij);
    f.nJ[0] = -nx * sj;
    f.nJ[1] = -ny * sj;
    f.tJ[0] = ny * sj;
    f.tJ[1] = -nx * sj;
    f.tJ[2] = -aj * rj;
  }
  return f;
}

/// y = A x over 3N entries (disk-major: x, y, theta of disk 0, then disk 1, ...).
inline void applyDamping(const std::vector<DampingForm>& forms, const std::vector<Real>& x,
                         std::vector<Real>& y) {
  std::fill(y.begin(), y.end(), Real(0));
  for (const DampingForm& f : forms) {
    const Real* xi = &x[3 * static_cast<size_t>(f.i)];
    Real* yi = &y[3 * static_cast<size_t>(f.i)];
    Real sn = f.nI[0] * xi[0] + f.nI[1] * xi[1];
    Real st = f.tI[0] * xi[0] + f.tI[1] * xi[1] + f.tI[2] * xi[2];
    if (f.j >= 0) {
      const Real* xj = &x[3 * static_cast<size_t>(f.j)];
      sn += f.nJ[0] * xj[0] + f.nJ[1] * xj[1];
      st += f.tJ[0] * xj[0] + f.tJ[1] * xj[1] + f.tJ[2] * xj[2];
    }
    sn *= f.wn;
    st *= f.wt;
    for (int a = 0; a < 2; ++a) yi[a] += sn * f.nI[a];
    for (int a = 0; a < 3; ++a) yi[a] += st * f.tI[a];
    if (f.j >= 0) {
      Real* yj = &y[3 * static_cast<size_t>(f.j)];
      for (int a = 0; a < 2; ++a) yj[a] += sn * f.nJ[a];
      for (int a = 0; a < 3; ++a) yj[a] += st * f.tJ[a];
    }
  }
}

/// Largest eigenvalue of the symmetric tridiagonal matrix (alpha, beta[1..]) by
/// bisection on Sturm counts (beta[k] couples k-1 and k; beta[0] unused).
inline Real largestTridiagonalEigenvalue(const std::vector<Real>& alpha,
                                         const std::vector<Real>& beta) {
  const size_t k = alpha.size();
  Real lo = alpha[0], hi = alpha[0];
  for (size_t r = 0; r < k; ++r) {  // Gershgorin interval
    const Real off = (r > 0 ? std::fabs(beta[r]) : 0) + (r + 1 < k ? std::fabs(beta[r + 1]) : 0);
    lo = std::min(lo, alpha[r] - off);
    hi = std::max(hi, alpha[r] + off);
  }
  auto countAbove = [&](Real x) {  // eigenvalues > x: negative pivots of T - x
    int n = 0;
    Real q = 1;
    for (size_t r = 0; r < k; ++r) {
      const Real b2 = r > 0 ? beta[r] * beta[r] : 0;
      q = (alpha[r] - x) - (r > 0 ? b2 / q : 0);
      if (q == 0) q = -1e-300;
      if (q > 0) ++n;
    }
    return n;
  };
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(std::fabs(hi), Real(1)); ++it) {
    const Real mid = Real(0.5) * (lo + hi);
    (countAbove(mid) > 0 ? lo : hi) = mid;
  }
  return hi;
}

/// lambda_max of A by Lanczos (no re-orthogonalisation: the extreme Ritz value
/// converges regardless) from a fixed pseudo-random start, so the same state gives the
/// same bits. Stops when the largest Ritz value changed by less than 1e-12 relative
/// over 8 iterations, on an invariant subspace, or after @p maxIterations.
inline Real largestDampingRate(const std::vector<DampingForm>& forms, int nDisks,
                               int maxIterations = 300) {
  if (forms.empty()) return 0;
  const size_t n = 3 * static_cast<size_t>(nDisks);
  std::vector<Real> v(n), vPrev(n, 0), w(n);
  std::uint64_t s = 0x9E3779B97F4A7C15ull;  // splitmix64: a start no mode is orthogonal to
  Real norm = 0;
  for (size_t r = 0; r < n; ++r) {
    s += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    v[r] = static_cast<Real>(z >> 11) * 0x1.0p-53 - Real(0.5);
    norm += v[r] * v[r];
  }
  norm = std::sqrt(norm);
  for (Real& x : v) x /= norm;
  std::vector<Real> alpha, beta{0};
  Real ritz = 0, ritzBefore = -1;
  for (int it = 0; it < maxIterations; ++it) {
    applyDamping(forms, v, w);
    Real a = 0;
    for (size_t r = 0; r < n; ++r) a += w[r] * v[r];
    Real b = 0;
    for (size_t r = 0; r < n; ++r) {
      w[r] -= a * v[r] + beta.back() * vPrev[r];
      b += w[r] * w[r];
    }
    b = std::sqrt(b);
    alpha.push_back(a);
    ritz = largestTridiagonalEigenvalue(alpha, beta);
    if (b <= 1e-14 * std::max(std::fabs(ritz), Real(1e-300))) break;  // invariant subspace
    if (it % 8 == 7) {
      if (std::fabs(ritz - ritzBefore) <= 1e-12 * ritz) break;
      ritzBefore = ritz;
    }
    beta.push_back(b);
    for (size_t r = 0; r < n; ++r) {
      vPrev[r] = v[r];
      v[r] = w[r] / b;
    }
  }
  return ritz;
}

}  // namespace forcechain
