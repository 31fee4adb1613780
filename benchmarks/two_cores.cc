// What two cores of this machine cost each other, in the threaded step's pattern: the
// ceiling of `forcechain bench`'s two-thread speed-up, measured without the engine.
//   g++ -O2 -march=native -fopenmp benchmarks/two_cores.cc -o /tmp/two_cores && /tmp/two_cores
// Prints three numbers (medians over repetitions):
//  1. one cache line handed back and forth between the two threads [ns per one-way
//     transfer]: what each line the threads share costs every step (the step's shared
//     lines: the disks and slot results at the boundary between the threads' halves);
//  2. a block of lines written by one thread and then read by the other, in bulk [ns per
//     line]: the same transfers with every miss in flight at once;
//  3. a phase of private work (a gather and an update over each thread's own arrays, no
//     line shared, L2-resident like the step at N = 2000) between barriers, as the
//     threaded step runs its phases: its time when the other thread idles at the
//     barrier against its time when both work, per phase [us];
//  4. the same work on the two halves of shared arrays, as the engine splits its columns
//     between threads (no line shared: the halves start on cache lines), first adjacent,
//     then @p gap doubles apart: the cost falls with the gap and is gone from about 640
//     doubles (5 KiB) on, which ThreadBlocks.h's gaps (4096 entries) give every column.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// 1. ping-pong: each thread waits for the other's value, then writes its own
double pingPong() {
  alignas(64) static std::atomic<long> line{0};
  const long rounds = 200000;
  double t0 = 0, t1 = 0;
#pragma omp parallel num_threads(2)
  {
    const int t = omp_get_thread_num();
#pragma omp barrier
    if (t == 0) t0 = omp_get_wtime();
    for (long r = 0; r < rounds; ++r) {
      const long want = 2 * r + t;  // thread 0 writes even values, thread 1 odd ones
      while (line.load(std::memory_order_acquire) != want) {
      }
      line.store(want + 1, std::memory_order_release);
    }
    if (t == 0) t1 = omp_get_wtime();
  }
  line = 0;
  return (t1 - t0) / (2.0 * rounds) * 1e9;
}

// 2. bulk: thread 0 writes `lines` lines, barrier, thread 1 reads them all
double bulk(int lines) {
  std::vector<double> data(8L * lines, 1.0);
  std::vector<double> per;
  double sink = 0;
#pragma omp parallel num_threads(2) reduction(+ : sink)
  {
    const int t = omp_get_thread_num();
    for (int rep = 0; rep < 400; ++rep) {
      if (t == 0)
        for (long k = 0; k < 8L * lines; k += 8) data[k] += 1;
#pragma omp barrier
      if (t == 1) {
        const double c0 = omp_get_wtime();
        double s = 0;
        for (long k = 0; k < 8L * lines; k += 8) s += data[k];
        sink += s;
        per.push_back((omp_get_wtime() - c0) / lines * 1e9);
      }
#pragma omp barrier
    }
  }
  if (sink == 0) std::printf(" ");
  return median(per);
}

// 3. and 4. phases between barriers: mode 0 thread 0 alone, 1 thread 1 alone, 2 both.
// gap < 0: each thread's own arrays (3); else halves of shared arrays, gap doubles apart
void phases(int n, long gap, double out[3][2]) {
  const int steps = 5000;
  const long span = gap < 0 ? n : n + gap;  // a half's first element to the next's
  double *sharedA = nullptr, *sharedO = nullptr;
  int* sharedI = nullptr;
  if (gap >= 0) {
    sharedA = static_cast<double*>(std::aligned_alloc(64, sizeof(double) * 2 * span));
    sharedO = static_cast<double*>(std::aligned_alloc(64, sizeof(double) * 2 * span));
    sharedI = static_cast<int*>(std::aligned_alloc(64, sizeof(int) * 2 * span));
  }
  for (int mode = 0; mode < 3; ++mode) {
    std::vector<double> busy[2];
#pragma omp parallel num_threads(2)
    {
      const int t = omp_get_thread_num();
      std::vector<double> ownA, ownO;
      std::vector<int> ownI;
      double* __restrict a;
      double* __restrict o;
      int* __restrict idx;
      if (gap < 0) {  // allocated and first written by this thread
        ownA.resize(n);
        ownO.resize(n);
        ownI.resize(n);
        a = ownA.data();
        o = ownO.data();
        idx = ownI.data();
      } else {
        a = sharedA + t * span;
        o = sharedO + t * span;
        idx = sharedI + t * span;
      }
      for (int i = 0; i < n; ++i) {
        a[i] = 1 + i * 1e-9;
        o[i] = 0;
        idx[i] = (i * 7 + 13 * (i % 64)) % n;
      }
      const bool work = mode == 2 || mode == t;
#pragma omp barrier
      for (int s = 0; s < steps; ++s) {
        const double c0 = omp_get_wtime();
        if (work)
          for (int r = 0; r < 8; ++r)
            for (int i = 0; i < n; ++i) o[i] = o[i] * 0.5 + a[idx[i]] * 0.25;
        busy[t].push_back(omp_get_wtime() - c0);
#pragma omp barrier
      }
      if (o[n / 2] < 0) std::printf(" ");
    }
    for (int t = 0; t < 2; ++t) out[mode][t] = median(busy[t]) * 1e6;
  }
  std::free(sharedA);
  std::free(sharedO);
  std::free(sharedI);
}

}  // namespace

int main() {
  std::vector<double> pp, b;
  for (int rep = 0; rep < 5; ++rep) {
    pp.push_back(pingPong());
    b.push_back(bulk(160));
  }
  std::printf("1. one line between the cores: %.0f ns per one-way transfer\n", median(pp));
  std::printf("2. 160 lines written by one core, read by the other: %.1f ns per line\n",
              median(b));
  for (int n : {2000, 20000}) {
    double out[3][2];
    phases(n, -1, out);
    std::printf(
        "3. private phase of %d elements: thread 0 alone %.2f us, thread 1 alone %.2f us; "
        "both working: %.2f and %.2f us\n",
        n, out[0][0], out[1][1], out[2][0], out[2][1]);
  }
  for (long gap : {0L, 64L, 256L, 512L, 640L, 1024L, 4096L}) {
    double out[3][2];
    phases(2000, gap, out);
    std::printf(
        "4. halves of shared arrays, %ld doubles apart, 2000 elements each: thread 0 alone "
        "%.2f us, thread 1 alone %.2f us; both working: %.2f and %.2f us\n",
        gap, out[0][0], out[1][1], out[2][0], out[2][1]);
  }
}
