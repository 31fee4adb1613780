#pragma once
/// Uniform cell grid over a rectangle, cells at least `cellSize` wide, points binned by a
/// counting sort so each cell's points are in increasing index order (deterministic).
#include <algorithm>
#include <cmath>
#include <vector>

#include "forcechain/core/Real.h"

namespace forcechain {

class CellList {
 public:
  /// Bin points (x[k], y[k]), k < n, into cells over [xmin, xmax] x [ymin, ymax].
  void build(const Real* x, const Real* y, int n, Real xmin, Real ymin, Real xmax, Real ymax,
             Real cellSize) {
    m_x0 = xmin;
    m_y0 = ymin;
    m_nx = std::max(1, static_cast<int>(std::floor((xmax - xmin) / cellSize)));
    m_ny = std::max(1, static_cast<int>(std::floor((ymax - ymin) / cellSize)));
    m_invW = m_nx / std::max(xmax - xmin, Real(1e-300));
    m_invH = m_ny / std::max(ymax - ymin, Real(1e-300));
    m_start.assign(static_cast<size_t>(m_nx) * m_ny + 1, 0);
    m_cellOf.resize(n);
    for (int k = 0; k < n; ++k) {
      m_cellOf[k] = cellIndex(x[k], y[k]);
      ++m_start[m_cellOf[k] + 1];
    }
    for (size_t c = 0; c + 1 < m_start.size(); ++c) m_start[c + 1] += m_start[c];
    m_items.resize(n);
    std::vector<int> fill(m_start.begin(), m_start.end() - 1);
    for (int k = 0; k < n; ++k) m_items[fill[m_cellOf[k]]++] = k;
  }

  int cellX(Real x) const {
    return std::clamp(static_cast<int>(std::floor((x - m_x0) * m_invW)), 0, m_nx - 1);
  }
  int cellY(Real y) const {
    return std::clamp(static_cast<int>(std::floor((y - m_y0) * m_invH)), 0, m_ny - 1);
  }
  int cellIndex(Real x, Real y) const { return cellY(y) * m_nx + cellX(x); }

  /// The points in cell order: entry a is point items()[a]; a cell's points are the
  /// entries [start(c), start(c + 1)), a row of cells' points one run of entries.
  const std::vector<int>& items() const { return m_items; }

  /// Call fn(a0, a1) for the runs of entries [a0, a1) that hold the 3x3 block of cells
  /// around (x, y): one run per row of cells (the cells of a row are consecutive), so a
  /// caller scans contiguous arrays it keeps in cell order. Clamped as forEachNear.
  template <class Fn>
  void forEachRunNear(Real x, Real y, Fn&& fn) const {
    const int cx = cellX(x), cy = cellY(y);
    const int gx0 = std::max(0, cx - 1), gx1 = std::min(m_nx - 1, cx + 1);
    for (int gy = std::max(0, cy - 1); gy <= std::min(m_ny - 1, cy + 1); ++gy)
      fn(m_start[gy * m_nx + gx0], m_start[gy * m_nx + gx1 + 1]);
  }

  /// Call fn(k) for every point in the 3x3 block of cells around (x, y). Points outside
  /// the rectangle are clamped into the border cells, so nothing is ever missed.
  template <class Fn>
  void forEachNear(Real x, Real y, Fn&& fn) const {
    const int cx = cellX(x), cy = cellY(y);
    for (int gy = std::max(0, cy - 1); gy <= std::min(m_ny - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(m_nx - 1, cx + 1); ++gx) {
        const int c = gy * m_nx + gx;
        for (int a = m_start[c]; a < m_start[c + 1]; ++a) fn(m_items[a]);
      }
  }

 private:
  Real m_x0 = 0, m_y0 = 0, m_invW = 1, m_invH = 1;
  int m_nx = 1, m_ny = 1;
  std::vector<int> m_start, m_items, m_cellOf;
};

}  // namespace forcechain
