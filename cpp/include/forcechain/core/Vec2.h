#pragma once
#include <cmath>

#include "forcechain/core/HostDevice.h"
#include "forcechain/core/Real.h"

namespace forcechain {

/// a b + c rounded once (IEEE 754 fusedMultiplyAdd). The pair law uses it at fixed
/// places (ContactLaw.h, NormalSpringDashpot.h, CundallStrack.h); every instruction-set
/// copy runs exactly those: the FMA instruction where the copy targets FMA, else libm's
/// fma, which rounds the same way. Nowhere else may the compiler fuse
/// (-ffp-contract=off), so the bits never depend on its choice.
FC_HOSTDEV FC_INLINE Real fmadd(Real a, Real b, Real c) { return std::fma(a, b, c); }

/// A plain 2-vector. Trivially copyable so kernels can pass it by value.
struct Vec2 {
  Real x;
  Real y;
};

FC_HOSTDEV inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
FC_HOSTDEV inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
FC_HOSTDEV inline Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
FC_HOSTDEV inline Vec2 operator*(Real s, Vec2 a) { return {s * a.x, s * a.y}; }
FC_HOSTDEV inline Real dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// 2D cross product a x b = a_x b_y - a_y b_x (docs/model.md#contact-law).
FC_HOSTDEV inline Real cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
FC_HOSTDEV inline Real norm2(Vec2 a) { return a.x * a.x + a.y * a.y; }
/// Tangent t = (-n_y, n_x) of docs/model.md#contact-law.
FC_HOSTDEV inline Vec2 perp(Vec2 n) { return {-n.y, n.x}; }

}  // namespace forcechain
