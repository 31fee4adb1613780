// The AVX2 floor of the dense pair kernel's first pass (the stuck-first dry law over
// every slot, PairKernel.cc's slotsBody): GCC's vectorisation of the engine's law against
// the same operations written in AVX2 intrinsics, 4 slots per step, with the disks'
// kinematics by scalar loads or from one 32-byte record per disk. Each hand form must
// give every bit of the law's results (checked first). A measuring instrument only: the
// engine runs the law of contact/PairSlot.h and nothing else.
//   g++ -O3 -ffp-contract=off -fno-math-errno -fno-trapping-math -mavx2 -mfma
//       -Icpp/include benchmarks/kernel_floor.cc -o /tmp/kfloor && /tmp/kfloor [reps] [N]
// (one line). -DFC_NO_SQRT: the hand forms with the square root and the division
// replaced by multiplications, for the bound only (wrong values; no bit check).
// Prints ns per slot, five rounds; synthetic slots: a jittered square lattice, each disk
// listed with 60 % of its four forward neighbours (about 2.4 slots per disk, a third of
// them touching), so N = 2000 holds ~4700 slots, N = 200 ~390 (all in L2).
#include <immintrin.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "forcechain/contact/PairSlot.h"

using namespace forcechain;

namespace {

#ifdef FC_NO_SQRT
constexpr bool kNoSqrt = true;
#else
constexpr bool kNoSqrt = false;
#endif

struct Slots {
  std::vector<double> x, y, vx, vy, w;  // per disk
  std::vector<double> record;           // x, y, vx, vy of disk i at 4 i
  std::vector<int> I, J;                // per slot
  std::vector<double> radI, radJ, mbar, xiX, xiY;
};

struct Results {
  std::vector<double> fx, fy, ti, tj, overlap, xiX, xiY;
  std::vector<long> sliding;
  explicit Results(size_t P)
      : fx(P), fy(P), ti(P), tj(P), overlap(P), xiX(P), xiY(P), sliding(P) {}
  bool operator==(const Results& o) const {
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    return same(fx, o.fx) && same(fy, o.fy) && same(ti, o.ti) && same(tj, o.tj) &&
           same(overlap, o.overlap) && same(xiX, o.xiX) && same(xiY, o.xiY) &&
           sliding == o.sliding;
  }
};

// The engine's loop (slotsBody, pass 1, advancing, stuck-first), vectorised by GCC.
__attribute__((noinline)) void lawLoop(const ContactParams& cp, double dt, const Slots& s,
                                       Results& r) {
  const double* __restrict px = s.x.data();
  const double* __restrict py = s.y.data();
  const double* __restrict pvx = s.vx.data();
  const double* __restrict pvy = s.vy.data();
  const double* __restrict pw = s.w.data();
  const int* __restrict I = s.I.data();
  const int* __restrict J = s.J.data();
  const double* __restrict radI = s.radI.data();
  const double* __restrict radJ = s.radJ.data();
  const double* __restrict mbar = s.mbar.data();
  const double* __restrict xiX = s.xiX.data();
  const double* __restrict xiY = s.xiY.data();
  double* __restrict fx = r.fx.data();
  double* __restrict fy = r.fy.data();
  double* __restrict ti = r.ti.data();
  double* __restrict tj = r.tj.data();
  double* __restrict ov = r.overlap.data();
  double* __restrict outX = r.xiX.data();
  double* __restrict outY = r.xiY.data();
  long* __restrict sl = r.sliding.data();
  const int P = static_cast<int>(s.I.size());
#pragma GCC ivdep
  for (int k = 0; k < P; ++k) {
    const int i = I[k], j = J[k];
    const Body bi{{px[i], py[i]}, {pvx[i], pvy[i]}, pw[i], radI[k]};
    const Body bj{{px[j], py[j]}, {pvx[j], pvy[j]}, pw[j], radJ[k]};
    const Vec2 before{xiX[k], xiY[k]};
    ContactHistory h{before, 0};
    ContactResult c;
    drySlot<Friction::kStuckOnly>(cp, bi, bj, mbar[k], dt, true, h, c);
    outX[k] = c.sliding ? before.x : h.xi.x;
    outY[k] = c.sliding ? before.y : h.xi.y;
    fx[k] = c.forceI.x;
    fy[k] = c.forceI.y;
    ti[k] = c.torqueI;
    tj[k] = c.torqueJ;
    ov[k] = c.overlap;
    sl[k] = c.sliding;
  }
}

// The same operations by hand, 4 slots per step. Record: the kinematics from records.
template <bool Record>
__attribute__((noinline)) void handLoop(const ContactParams& cp, double dt, const Slots& s,
                                        Results& r) {
  typedef __m256d V;
  const double *px = s.x.data(), *py = s.y.data(), *pvx = s.vx.data(), *pvy = s.vy.data();
  const double *pw = s.w.data(), *rec = s.record.data();
  const int *I = s.I.data(), *J = s.J.data();
  const double *radI = s.radI.data(), *radJ = s.radJ.data(), *mbar = s.mbar.data();
  const double *xiX = s.xiX.data(), *xiY = s.xiY.data();
  double *fx = r.fx.data(), *fy = r.fy.data(), *ti = r.ti.data(), *tj = r.tj.data();
  double *ov = r.overlap.data(), *outX = r.xiX.data(), *outY = r.xiY.data();
  long* sl = r.sliding.data();
  const V nls = _mm256_set1_pd(-cp.leverShrink), kn = _mm256_set1_pd(cp.kn);
  const V gN = _mm256_set1_pd(cp.gammaN), floor = _mm256_set1_pd(cp.normalFloor);
  const V vdt = _mm256_set1_pd(dt), gT = _mm256_set1_pd(cp.gammaT);
  const V kt = _mm256_set1_pd(cp.kt), mu = _mm256_set1_pd(cp.mu), one = _mm256_set1_pd(1);
  const V absMask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const int P = static_cast<int>(s.I.size());
  for (int k = 0; k + 4 <= P; k += 4) {
    const int *i = I + k, *j = J + k;
    V xi, yi, vxi, vyi, xj, yj, vxj, vyj;
    auto lanes = [](const double* v, const int* q) {
      return _mm256_set_pd(v[q[3]], v[q[2]], v[q[1]], v[q[0]]);
    };
    auto records = [rec](const int* q, V& a, V& b, V& c, V& d) {
      const V r0 = _mm256_loadu_pd(rec + 4 * q[0]), r1 = _mm256_loadu_pd(rec + 4 * q[1]);
      const V r2 = _mm256_loadu_pd(rec + 4 * q[2]), r3 = _mm256_loadu_pd(rec + 4 * q[3]);
      const V t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
      const V t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
      a = _mm256_permute2f128_pd(t0, t2, 0x20);
      b = _mm256_permute2f128_pd(t1, t3, 0x20);
      c = _mm256_permute2f128_pd(t0, t2, 0x31);
      d = _mm256_permute2f128_pd(t1, t3, 0x31);
    };
    if (Record) {
      records(i, xi, yi, vxi, vyi);
      records(j, xj, yj, vxj, vyj);
    } else {
      xi = lanes(px, i), yi = lanes(py, i), vxi = lanes(pvx, i), vyi = lanes(pvy, i);
      xj = lanes(px, j), yj = lanes(py, j), vxj = lanes(pvx, j), vyj = lanes(pvy, j);
    }
    const V wi = lanes(pw, i), wj = lanes(pw, j);
    const V ri = _mm256_loadu_pd(radI + k), rj = _mm256_loadu_pd(radJ + k);
    const V mb = _mm256_loadu_pd(mbar + k);
    const V bx = _mm256_loadu_pd(xiX + k), by = _mm256_loadu_pd(xiY + k);
    // drySlot and touchingContact, operation for operation
    const V rx = xi - xj, ry = yi - yj;
    const V r2 = rx * rx + ry * ry;
    const V rsum = ri + rj;
    const V touching = _mm256_cmp_pd(r2, rsum * rsum, _CMP_LT_OQ);
#ifdef FC_NO_SQRT
    const V rr = r2 * _mm256_set1_pd(0.5);
    const V inv = rr * one;
#else
    const V rr = _mm256_sqrt_pd(r2);
    const V inv = one / rr;
#endif
    const V nx = inv * rx, ny = inv * ry;  // t = (-ny, nx)
    const V overlap = rsum - rr;
    const V ai = _mm256_fmadd_pd(nls, overlap, ri), aj = _mm256_fmadd_pd(nls, overlap, rj);
    const V vx = vxi - vxj, vy = vyi - vyj;
    const V vn = _mm256_fmadd_pd(vx, nx, vy * ny);
    const V spin = _mm256_fmadd_pd(ai, wi, aj * wj);
    const V vtx = _mm256_fmadd_pd(-spin, -ny, _mm256_fmadd_pd(-vn, nx, vx));
    const V vty = _mm256_fmadd_pd(-spin, nx, _mm256_fmadd_pd(-vn, ny, vy));
    V fn = _mm256_fmadd_pd(kn, overlap, -(gN * mb * vn));
    fn = _mm256_blendv_pd(fn, floor, _mm256_cmp_pd(fn, floor, _CMP_LT_OQ));
    V sx = _mm256_fmadd_pd(vdt, vtx, bx), sy = _mm256_fmadd_pd(vdt, vty, by);
    const V sn = _mm256_fmadd_pd(nx, sx, ny * sy);
    sx = _mm256_fmadd_pd(-sn, nx, sx);
    sy = _mm256_fmadd_pd(-sn, ny, sy);
    const V damp = gT * mb;
    const V ftx = -_mm256_fmadd_pd(kt, sx, damp * vtx);
    const V fty = -_mm256_fmadd_pd(kt, sy, damp * vty);
    const V fs2 = _mm256_fmadd_pd(ftx, ftx, fty * fty);
    const V cap = mu * _mm256_and_pd(fn, absMask);
    const V sliding = _mm256_and_pd(_mm256_cmp_pd(fs2, cap * cap, _CMP_GT_OQ), touching);
    const V nxft = _mm256_fmadd_pd(nx, fty, -(ny * ftx));
    _mm256_storeu_pd(fx + k, _mm256_and_pd(touching, _mm256_fmadd_pd(fn, nx, ftx)));
    _mm256_storeu_pd(fy + k, _mm256_and_pd(touching, _mm256_fmadd_pd(fn, ny, fty)));
    _mm256_storeu_pd(ti + k, _mm256_and_pd(touching, -ai * nxft));
    _mm256_storeu_pd(tj + k, _mm256_and_pd(touching, -aj * nxft));
    _mm256_storeu_pd(ov + k, _mm256_and_pd(touching, overlap));
    _mm256_storeu_pd(outX + k, _mm256_blendv_pd(_mm256_and_pd(touching, sx), bx, sliding));
    _mm256_storeu_pd(outY + k, _mm256_blendv_pd(_mm256_and_pd(touching, sy), by, sliding));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(sl + k),
                        _mm256_srli_epi64(_mm256_castpd_si256(sliding), 63));
  }
}

Slots makeSlots(int N) {
  std::mt19937_64 g(1);
  std::uniform_real_distribution<double> u(0, 1);
  Slots s;
  std::vector<double> rad(N);
  const int side = 45;
  for (int i = 0; i < N; ++i) {
    rad[i] = u(g) < 0.5 ? 0.5 : 0.7;
    s.x.push_back((i % side) * 1.18 + 0.05 * u(g));
    s.y.push_back((i / side) * 1.18 + 0.05 * u(g));
    s.vx.push_back(1e-3 * (u(g) - 0.5));
    s.vy.push_back(1e-3 * (u(g) - 0.5));
    s.w.push_back(1e-3 * (u(g) - 0.5));
    for (double v : {s.x.back(), s.y.back(), s.vx.back(), s.vy.back()}) s.record.push_back(v);
  }
  for (int i = 0; i < N; ++i)
    for (int dj : {1, side - 1, side, side + 1})
      if (i + dj < N && u(g) < 0.6) {
        s.I.push_back(i);
        s.J.push_back(i + dj);
      }
  s.I.resize(s.I.size() / 4 * 4);  // whole steps of 4
  s.J.resize(s.I.size());
  for (size_t k = 0; k < s.I.size(); ++k) {
    s.radI.push_back(rad[s.I[k]]);
    s.radJ.push_back(rad[s.J[k]]);
    s.mbar.push_back(0.5 * (1 + u(g)));
    s.xiX.push_back(1e-4 * (u(g) - 0.5));
    s.xiY.push_back(1e-4 * (u(g) - 0.5));
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 2000;
  const int N = argc > 2 ? std::atoi(argv[2]) : 2000;
  const Slots s = makeSlots(N);
  const size_t P = s.I.size();
  ContactParams cp{1e4, 0.5e4, 10, 5, 0.5};
  cp = withReciprocals(cp);
  const double dt = 0.02;
  using Loop = void (*)(const ContactParams&, double, const Slots&, Results&);
  const Loop loops[] = {lawLoop, handLoop<false>, handLoop<true>};
  const char* names[] = {"the law, GCC", "by hand, loads", "by hand, records"};
  Results ref(P);
  lawLoop(cp, dt, s, ref);
  int touching = 0;
  for (double o : ref.overlap) touching += o > 0;
  std::printf("%zu slots, %d touching\n", P, touching);
  for (int v = 1; v < 3; ++v) {
    Results r(P);
    loops[v](cp, dt, s, r);
    if (!(r == ref) && !kNoSqrt) {
      std::printf("%s: not the law's bits\n", names[v]);
      return 1;
    }
  }
  Results r(P);
  for (int round = 0; round < 5; ++round) {
    for (int v = 0; v < 3; ++v) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int rep = 0; rep < reps; ++rep) loops[v](cp, dt, s, r);
      const double ns = std::chrono::duration<double, std::nano>(
                            std::chrono::steady_clock::now() - t0).count() / reps / P;
      std::printf("%s %.2f   ", names[v], ns);
    }
    std::printf("ns per slot\n");
  }
}
