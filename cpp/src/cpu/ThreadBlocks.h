#pragma once
/// The threaded step's storage: each thread's block of a column (its disks, the slots of
/// its rows, the terms of its sums) kGap entries apart from the next thread's.
///
/// Why: on the CPUs measured (benchmarks/HISTORY.md, "two_cores.cc line 4"), a thread
/// streaming its half of an array up to the other thread's half slows the other thread
/// down by 15-25 % of a tight loop while both work, whatever the line alignment: the
/// hardware prefetchers run past the end of a stream into the next page, which the other
/// thread is working on. Halves 5 KiB or more apart cost nothing. The one-thread
/// path keeps the plain layout; the threaded step copies into this one on entry, runs,
/// and copies back: the same operations on the same values, so the same bits.
#include <algorithm>
#include <vector>

#include "Column.h"

namespace forcechain {

/// T blocks of an index space [0, first[T]) placed in a storage of `storage` entries:
/// block t's entries [first[t], first[t+1]) at [at[t], at[t] + its length). Gaps and the
/// space before the first and after the last block hold no entry.
struct Blocks {
  /// kGap entries before each block and after the last: 32 KiB of doubles, 16 KiB of ints,
  /// 4 KiB of bytes, so that no thread's last page or the page after it holds another's
  /// entries.
  static constexpr long kGap = 4096;
  std::vector<long> first;  ///< shape (T + 1,): each block's first index, then the end
  std::vector<long> at;     ///< shape (T,): each block's first storage index
  long storage = 0;         ///< entries in storage, gaps included

  /// Blocks starting at @p first (shape (T + 1,), non-decreasing), each placed at a
  /// multiple of @p align, @p gap entries after the last.
  static Blocks place(std::vector<long> first, long gap, long align) {
    Blocks B;
    const size_t T = first.size() - 1;
    long s = gap;
    for (size_t t = 0; t < T; ++t) {
      s = (s + align - 1) / align * align;
      B.at.push_back(s);
      s += first[t + 1] - first[t] + gap;
    }
    B.storage = (s + align - 1) / align * align;
    B.first = std::move(first);
    return B;
  }
  int count() const { return static_cast<int>(at.size()); }
  long length(int t) const { return first[t + 1] - first[t]; }
  long end(int t) const { return at[t] + length(t); }  ///< block t's storage end
  /// Storage index of entry @p i.
  long operator()(long i) const {
    const int t = static_cast<int>(std::upper_bound(first.begin() + 1, first.end() - 1, i) -
                                   (first.begin() + 1));
    return i - first[t] + at[t];
  }

  /// @p out (shape (storage,), resized, not fresh: the copies reuse their pages; its gaps
  /// hold nothing read) holds @p in's block @p t. One call per block, any thread each:
  /// the thread that steps a block writes it, so the block starts in that core's cache.
  template <class C>
  void spreadBlock(int t, const C& in, C& out) const {
    std::copy(in.begin() + first[t], in.begin() + first[t + 1], out.begin() + at[t]);
  }
  /// The reverse: block @p t of @p out (shape (first[T],)) from @p in.
  template <class C>
  void collectBlock(int t, const C& in, C& out) const {
    std::copy(in.begin() + at[t], in.begin() + end(t), out.begin() + first[t]);
  }
  /// The entry blocks of ranges indexed by this space's entries: entry i owns
  /// [start[i], start[i+1]) (start shape (first[T] + 1,)); block t's entries are those of
  /// its indices, placed as place() does.
  Blocks ranges(const Column<int>& start, long gap, long align) const {
    std::vector<long> f;
    for (long i : first) f.push_back(start[i]);
    return place(std::move(f), gap, align);
  }
  /// @p start's ranges in storage (@p out, resized to storage + 1), block @p t's part
  /// (the gap before it, and after the last block the rest): index i's range moves with
  /// its block of @p entries; an index in a gap owns nothing, except the one before each
  /// block, which owns the entry gap before it (nothing reads an owner of a gap).
  void spreadStartsBlock(int t, const Column<int>& start, const Blocks& entries,
                         Column<int>& out) const {
    const int value = static_cast<int>(t == 0 ? 0 : entries.end(t - 1));  // the gap's
    for (long s = t == 0 ? 0 : end(t - 1); s < at[t]; ++s) out[s] = value;
    const long shift = entries.at[t] - entries.first[t];
    for (long i = first[t]; i < first[t + 1]; ++i)
      out[i - first[t] + at[t]] = static_cast<int>(start[i] + shift);
    if (t + 1 == count())
      for (long s = end(t); s <= storage; ++s) out[s] = static_cast<int>(entries.end(t));
  }
};

/// The blocks of the threaded step over N disks: T blocks starting on cache lines of the
/// disks' columns (a multiple of 8 disks), the split every thread count has used so far.
inline Blocks diskBlocks(int n, int threads) {
  constexpr long kLine = kCacheLine / 8;  // doubles per cache line
  std::vector<long> first;
  for (int u = 0; u < threads; ++u) first.push_back(long(n) * u / threads / kLine * kLine);
  first.push_back(n);
  return Blocks::place(std::move(first), Blocks::kGap, kLine);
}

}  // namespace forcechain
