// The visco-elastic Hertz-Mindlin contact law of SPEC §2 as a pure function
// of the contact state, so that it can be tested with no simulation around it
// and inlined into the force loop. Features are compile-time switches.
#pragma once
#include <cmath>

#include "libcommon/material.hpp"

namespace lsc {

// What the force loop needs to know about one touching pair.
struct ContactGeometry {
  Vec3 n;         // unit normal, from j to i
  Scalar xi;      // overlap R_i + R_j - |r_i - r_j| > 0
  Scalar r_star;  // R_i R_j / (R_i + R_j)
  Vec3 v_rel;     // velocity of i relative to j at the contact point
};

// Force on sphere i (j gets the opposite). `spring` is the stored Mindlin
// spring of the pair: rotated into the current tangent plane, incremented
// and reset on sliding here. Friction=false ignores and leaves it at zero.
template <bool Friction, bool Damping>
inline Vec3 contact_force(const PairMaterial& m, const ContactGeometry& c, Scalar dt, Vec3& spring) {
  const Scalar sqrt_xi = std::sqrt(c.xi), sqrt_r = std::sqrt(c.r_star);
  const Scalar k = 4.0 / 3.0 * m.e_star * sqrt_r;               // Hertz stiffness k = 4/3 E* sqrt(R*)
  const Scalar vn = c.v_rel.dot(c.n);                           // = -d(xi)/dt
  Scalar fn = k * c.xi * sqrt_xi;                               // Hertz: k xi^(3/2)
  if constexpr (Damping) fn -= 1.5 * m.a_n * k * sqrt_xi * vn;  // BSHP damping, Brilliantov 1996
  fn = std::fmax(fn, Scalar(0));                                // no attraction
  Vec3 f = fn * c.n;
  if constexpr (Friction) {
    const Vec3 vt = c.v_rel - vn * c.n;
    const Scalar sqrt_rxi = sqrt_r * sqrt_xi;  // sqrt(R* xi)
    // Keep the spring in the current tangent plane, with its length (the
    // contact rotates as a rigid pair: the spring rotates with it).
    const Scalar len2 = spring.squaredNorm();
    if (len2 > 0) {
      spring -= spring.dot(c.n) * c.n;
      const Scalar proj2 = spring.squaredNorm();
      if (proj2 > 0) spring *= std::sqrt(len2 / proj2);
    }
    spring -=
        8 * m.g_star * sqrt_rxi * dt * vt;     // Mindlin no-slip spring, incremental: ∫ 8 G* sqrt(R* xi) ds
    const Vec3 damp = -m.a_t * sqrt_rxi * vt;  // tangential damping A_t sqrt(R* xi) v_t
    Vec3 ft = spring + damp;
    const Scalar cap = m.mu * fn;  // Coulomb: |F_t| <= mu F_n
    const Scalar ft2 = ft.squaredNorm();
    if (ft2 > cap * cap) {
      ft *= cap / std::sqrt(ft2);
      spring = ft - damp;  // consistent reset on sliding (Luding 2008, eq. 17)
    }
    f += ft;
  }
  return f;
}

}  // namespace lsc
