#pragma once
/// Contact stress tensor of docs/model.md#observables: sigma_ab = 1/(2A) sum_i sum_c (F_a r_b + F_b r_a), r
/// from the disk centre to the contact point, F the total contact force on the disk.
#include <cmath>
#include <utility>

#include "forcechain/core/Real.h"

namespace forcechain {

struct StressSummary {
  Real sigma[3];   ///< xx, xy, yy [force / length]
  Real s1, s2;     ///< principal values, |s1| >= |s2|
  Real anisotropy; ///< tau_a = (s1 - s2) / (s1 + s2)
  Real pressure;   ///< -(s1 + s2) / 2
};

class StressAccumulator {
 public:
  /// One interior-interior contact: force (fx, fy) on i, normal n from j to i, centre
  /// distance r. The two disks' contact points lie at -a_i n and +a_j n with
  /// a_i + a_j = r, so the pair adds -(F_a n_b + F_b n_a) r.
  void add(Real fx, Real fy, Real nx, Real ny, Real r) {
    m_xx -= 2 * fx * nx * r;
    m_xy -= (fx * ny + fy * nx) * r;
    m_yy -= 2 * fy * ny * r;
  }
  StressSummary summary(Real area) const {
    StressSummary s{};
    const Real f = 1 / (2 * area);
    s.sigma[0] = m_xx * f;
    s.sigma[1] = m_xy * f;
    s.sigma[2] = m_yy * f;
    const Real mean = Real(0.5) * (s.sigma[0] + s.sigma[2]);
    const Real half = Real(0.5) * (s.sigma[0] - s.sigma[2]);
    const Real rad = std::sqrt(half * half + s.sigma[1] * s.sigma[1]);
    Real a = mean + rad, b = mean - rad;
    if (std::fabs(b) > std::fabs(a)) std::swap(a, b);
    s.s1 = a;
    s.s2 = b;
    s.anisotropy = (a + b) != 0 ? (a - b) / (a + b) : std::nan("");
    s.pressure = -Real(0.5) * (a + b) + Real(0);  // + 0 turns -0 into +0
    return s;
  }

 private:
  Real m_xx = 0, m_xy = 0, m_yy = 0;
};

}  // namespace forcechain
