#include "Disks.h"

#include <stdexcept>

namespace forcechain {

Disks::Disks(std::vector<Real> x_, std::vector<Real> y_, std::vector<Real> d_,
             std::vector<Real> m_, std::vector<Real> vx_, std::vector<Real> vy_,
             std::vector<Real> w_)
    : x(x_.begin(), x_.end()), y(y_.begin(), y_.end()), vx(vx_.begin(), vx_.end()),
      vy(vy_.begin(), vy_.end()), w(w_.begin(), w_.end()), d(d_.begin(), d_.end()),
      m(m_.begin(), m_.end()) {
  const size_t N = x.size();
  if (y.size() != N || d.size() != N || m.size() != N || vx.size() != N || vy.size() != N ||
      w.size() != N)
    throw std::invalid_argument("all particle arrays must have the same length");
  th.assign(N, 0);
  rad.resize(N);
  invM.resize(N);
  invI.resize(N);
  for (size_t i = 0; i < N; ++i) {
    rad[i] = Real(0.5) * d[i];
    invM[i] = 1 / m[i];
    invI[i] = 1 / (m[i] * d[i] * d[i] / 8);  // uniform disk, I = m d^2 / 8 (docs/model.md#particles)
  }
  fx.assign(N, 0);
  fy.assign(N, 0);
  tq.assign(N, 0);
}

void Disks::separateEvaluationVelocities(bool on) {
  separate = on;
  evaluateAtState();
}

void Disks::evaluateAtState() {
  if (separate) {
    evx = vx;
    evy = vy;
    ew = w;
  } else {
    evx.clear();
    evy.clear();
    ew.clear();
  }
}

namespace {
// every column but Gear's ev*
constexpr Column<Real> Disks::*kSpread[] = {&Disks::x,  &Disks::y,   &Disks::th,   &Disks::vx,
                                           &Disks::vy, &Disks::w,   &Disks::d,    &Disks::rad,
                                           &Disks::m,  &Disks::invM, &Disks::invI, &Disks::fx,
                                           &Disks::fy, &Disks::tq};
constexpr Column<Real> Disks::*kState[] = {&Disks::x,  &Disks::y, &Disks::th,
                                          &Disks::vx, &Disks::vy, &Disks::w,
                                          &Disks::fx, &Disks::fy, &Disks::tq};
constexpr Column<Real> Disks::*kEvaluation[] = {&Disks::evx, &Disks::evy, &Disks::ew};
}  // namespace

void Disks::permute(const std::vector<int>& from) {
  auto move = [&](Column<Real>& c) {
    if (c.size() != from.size()) return;  // Gear's ev* only with Gear
    Column<Real> moved(c.size());
    for (size_t p = 0; p < from.size(); ++p) moved[p] = c[from[p]];
    c = std::move(moved);
  };
  for (auto c : kSpread) move(this->*c);
  for (auto c : kEvaluation) move(this->*c);
}

void Disks::prepareSpread(Disks& out, const Blocks& B) const {
  for (auto c : kSpread) (out.*c).resize(B.storage);
  out.separate = false;
}

void Disks::spreadBlock(Disks& out, const Blocks& B, int t) const {
  for (auto c : kSpread) B.spreadBlock(t, this->*c, out.*c);
}

void Disks::collectStateBlock(const Disks& spread, const Blocks& B, int t) {
  for (auto c : kState) B.collectBlock(t, spread.*c, this->*c);
}

}  // namespace forcechain
