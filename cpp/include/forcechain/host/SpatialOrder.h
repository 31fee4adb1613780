#pragma once
/// A spatial order of disks: horizontal strips of a given height, bottom to top, each
/// strip left to right. A disk's partners then lie in its own strip and the ones beside,
/// within about two strips' worth of indices of it, so the pair loops' gathers stay in
/// cache and the threads' blocks (contiguous index ranges) meet along one strip.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "forcechain/core/Real.h"

namespace forcechain {

/// The disks (x[k], y[k]), k < n, in strip order: the result's entry p is the index of
/// the disk that goes to place p. @param stripHeight [d], > 0. Ties (same strip, same x)
/// go by index, so the order is a function of the positions and indices alone.
inline std::vector<int> stripOrder(const Real* x, const Real* y, int n, Real stripHeight) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  const Real y0 = *std::min_element(y, y + n);
  std::vector<long> strip(n);
  for (int k = 0; k < n; ++k) strip[k] = static_cast<long>(std::floor((y[k] - y0) / stripHeight));
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (strip[a] != strip[b]) return strip[a] < strip[b];
    if (x[a] != x[b]) return x[a] < x[b];
    return a < b;
  });
  return order;
}

}  // namespace forcechain
