// The visco-elastic Hertz-Mindlin contact law of SPEC §2 as a pure function
// of the contact state, so that it can be tested with no simulation around it
// and inlined into the force loop. Features are compile-time switches.
#pragma once
#include <cmath>

#include "libcommon/engine/material.hpp"

namespace lsc {

// a where `c`, else b, component by component (a select, not a branch).
[[gnu::always_inline]] inline Vec3 select(bool c, const Vec3& a, const Vec3& b) {
  return {c ? a.x() : b.x(), c ? a.y() : b.y(), c ? a.z() : b.z()};
}

// What the force loop needs to know about one pair.
struct ContactGeometry {
  Vec3 n;         // unit normal, from j to i
  Scalar xi;      // overlap R_i + R_j - |r_i - r_j| > 0; 0 for a listed pair not touching
  Scalar r_star;  // R_i R_j / (R_i + R_j)
  Vec3 v_rel;     // velocity of i relative to j at the contact point
};

// Force on sphere i (j gets the opposite); finite and zero at xi = 0, with
// the spring reset there (the pair loop evaluates it for every listed pair
// and keeps the result only where they touch). `spring` is the stored Mindlin
// spring of the pair: projected onto the current tangent plane and rescaled
// to its length, incremented, and reset on sliding here. Friction=false ignores and leaves it at zero.
template <bool Friction, bool Damping>
[[gnu::always_inline]] inline Vec3 contact_force(const PairMaterial& m, const ContactGeometry& c, Scalar dt,
                                                 Vec3& spring) {
  // One square root: k sqrt(xi) = 4/3 E* sqrt(R* xi), as k is linear in sqrt(R*).
  const Scalar sqrt_rxi = std::sqrt(c.r_star * c.xi);
  const Scalar k_sqrt_xi = hertz_stiffness(m.e_star, sqrt_rxi);
  const Scalar vn = c.v_rel.dot(c.n);  // = -d(xi)/dt
  // Damped Hertz force F_n = k xi^(3/2) + 3/2 A_n k sqrt(xi) dxi/dt
  //                        = k sqrt(xi) (xi + 3/2 A_n dxi/dt): paper Eq. (1),
  // Brilliantov, Spahn, Hertzsch & Poeschel 1996 (PRE 53, 5382).
  Scalar fn = c.xi;
  if constexpr (Damping) fn -= 1.5 * m.a_n * vn;
  fn *= k_sqrt_xi;
  fn = fn > 0 ? fn : Scalar(0);  // no attraction (as fmax: inline, not a libm call)
  Vec3 f = fn * c.n;
  if constexpr (Friction) {
    const Vec3 vt = c.v_rel - vn * c.n;
    // Keep the spring in the current tangent plane: project it and rescale
    // it to its length (a contact turning as a rigid pair keeps its spring).
    // Written with selects, not branches, so that the loop over pairs vectorises.
    const Scalar len2 = spring.squaredNorm();
    spring -= spring.dot(c.n) * c.n;
    const Scalar proj2 = spring.squaredNorm();
    // (Divisions by a safe denominator, so that no lane divides by zero and
    // they vectorise without masks.)
    const Scalar rescale = std::sqrt(len2 / (proj2 > 0 ? proj2 : Scalar(1)));
    spring *= proj2 > 0 ? rescale : Scalar(1);
    // Tangential force, paper Eq. (4): the incremental Mindlin no-slip
    // spring ∫ 8 G* sqrt(R* xi) ds (Mindlin 1949; Di Renzo & Di Maio 2004)
    // plus the damping A_t sqrt(R* xi) v_t (Parteli & Poeschel 2016), capped
    // by Coulomb, |F_t| <= mu F_n.
    spring -= 8 * m.g_star * sqrt_rxi * dt * vt;
    const Vec3 damp = -m.a_t * sqrt_rxi * vt;
    Vec3 ft = spring + damp;
    const Scalar cap = m.mu * fn;
    const Scalar ft2 = ft.squaredNorm();
    const bool slide = ft2 > cap * cap;
    const Scalar shrink = cap / std::sqrt(slide ? ft2 : Scalar(1));
    ft *= slide ? shrink : Scalar(1);
    spring = select(slide, ft - damp, spring);  // consistent reset on sliding (Luding 2008, eq. 17)
    f += ft;
  }
  return f;
}

}  // namespace lsc
