// Vector throughput of double division and square root on this CPU: the floor of the
// contact law (docs/model.md#contact-law: 4 divisions and 2 square roots per evaluation).
//   g++ -O3 -fno-math-errno -mavx512f -mprefer-vector-width=512 \
//       benchmarks/div_sqrt_throughput.cc -o /tmp/divsqrt && /tmp/divsqrt
// (or -mavx2, -msse2). Prints ns per element; the arrays stay in L1.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  const int n = 4096, reps = 100000;
  std::vector<double> a(n), b(n), c(n);
  for (int i = 0; i < n; ++i) {
    a[i] = 1.0 + i * 1e-3;
    b[i] = 2.0 + i * 1e-4;
  }
  double* __restrict pa = a.data();
  double* __restrict pb = b.data();
  double* __restrict pc = c.data();
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  for (int r = 0; r < reps; ++r) {
    for (int i = 0; i < n; ++i) pc[i] = pa[i] / pb[i];
    asm volatile("" ::: "memory");
  }
  auto t1 = clock::now();
  for (int r = 0; r < reps; ++r) {
    for (int i = 0; i < n; ++i) pc[i] = std::sqrt(pa[i]);
    asm volatile("" ::: "memory");
  }
  auto t2 = clock::now();
  const double count = double(n) * reps;
  std::printf("division %.3f ns, square root %.3f ns per element\n",
              std::chrono::duration<double>(t1 - t0).count() / count * 1e9,
              std::chrono::duration<double>(t2 - t1).count() / count * 1e9);
}
