#pragma once
#include <numeric>
#include <vector>

namespace forcechain {

/// Disjoint sets with union by size and path halving.
class UnionFind {
 public:
  explicit UnionFind(int n) : m_parent(n), m_size(n, 1) {
    std::iota(m_parent.begin(), m_parent.end(), 0);
  }
  int find(int a) {
    while (m_parent[a] != a) {
      m_parent[a] = m_parent[m_parent[a]];
      a = m_parent[a];
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (m_size[a] < m_size[b]) std::swap(a, b);
    m_parent[b] = a;
    m_size[a] += m_size[b];
  }
  bool connected(int a, int b) { return find(a) == find(b); }

 private:
  std::vector<int> m_parent;
  std::vector<int> m_size;
};

}  // namespace forcechain
