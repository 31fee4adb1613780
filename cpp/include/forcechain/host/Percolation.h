#pragma once
/// Exact force-percolation thresholds (docs/model.md#observables) in one union-find pass.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "forcechain/core/Real.h"
#include "forcechain/host/UnionFind.h"
#include "forcechain/walls/WallKinematics.h"  // WallBit

namespace forcechain {

struct Thresholds {
  Real x;  ///< F*_x in units of <f>; -1 if even the contact network does not span in x
  Real y;
};

/// F* = sup{F : {i : f_i > F <f>} spans}. Disks are added in decreasing f_i (ties added
/// together) to union-finds with virtual wall nodes (left/right, bottom/top); the first f at which the left
/// and right nodes join gives F*_x = f / <f> (likewise y).
/// @param f       per-disk force f_i, shape (N,)
/// @param ci, cj  interior-interior contacts (each once), shape (C,)
/// @param wallTouch per-disk WallBit mask, shape (N,)
inline Thresholds percolationThresholds(const std::vector<Real>& f, const std::vector<int>& ci,
                                        const std::vector<int>& cj,
                                        const std::vector<std::uint8_t>& wallTouch, Real fMean) {
  const int N = static_cast<int>(f.size());
  Thresholds out{-1, -1};
  if (!(fMean > 0)) return out;
  // adjacency in CSR
  std::vector<int> start(N + 1, 0), adj(2 * ci.size());
  for (size_t k = 0; k < ci.size(); ++k) {
    ++start[ci[k] + 1];
    ++start[cj[k] + 1];
  }
  for (int i = 0; i < N; ++i) start[i + 1] += start[i];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t k = 0; k < ci.size(); ++k) {
    adj[fill[ci[k]]++] = cj[k];
    adj[fill[cj[k]]++] = ci[k];
  }
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] > f[b]; });

  // Two structures: with all four virtual nodes in one, a disk touching the bottom and
  // the top would join left to right through them (a path through a wall is no path).
  const int L = N, R = N + 1, B = N, T = N + 1;
  UnionFind ufx(N + 2), ufy(N + 2);
  std::vector<char> active(N, 0);
  bool doneX = false, doneY = false;
  int k = 0;
  while (k < N && !(doneX && doneY)) {
    const Real level = f[order[k]];
    if (!(level > 0)) break;  // the set {f_i > F <f>} with F >= 0 never holds f_i = 0 disks
    int e = k;
    while (e < N && f[order[e]] == level) {  // add the whole tie group
      const int i = order[e++];
      active[i] = 1;
      for (int a = start[i]; a < start[i + 1]; ++a)
        if (active[adj[a]]) {
          ufx.unite(i, adj[a]);
          ufy.unite(i, adj[a]);
        }
      const std::uint8_t w = wallTouch[i];
      if (w & kLeft) ufx.unite(i, L);
      if (w & kRight) ufx.unite(i, R);
      if (w & kBottom) ufy.unite(i, B);
      if (w & kTop) ufy.unite(i, T);
    }
    if (!doneX && ufx.connected(L, R)) {
      out.x = level / fMean;
      doneX = true;
    }
    if (!doneY && ufy.connected(B, T)) {
      out.y = level / fMean;
      doneY = true;
    }
    k = e;
  }
  return out;
}

}  // namespace forcechain
