// The visco-elastic Hertz-Mindlin contact law of SPEC §2 as a pure function
// of the contact state, so that it can be tested with no simulation around it
// and inlined into the force loop. Features are compile-time switches.
#pragma once
#include <cmath>
#include <utility>

#include "libcommon/engine/material.hpp"

namespace lsc {

// The pair kernel's vectors: of its real type T, double, or float in the
// mixed-precision kernel (Simulation::set_mixed_precision).
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

// a where `c`, else b, component by component (a select, not a branch).
template <class T>
[[gnu::always_inline]] inline V3<T> select(bool c, const V3<T>& a, const V3<T>& b) {
  return {c ? a.x() : b.x(), c ? a.y() : b.y(), c ? a.z() : b.z()};
}

// What the force loop needs to know about one pair.
template <class T>
struct ContactGeometryT {
  V3<T> n;       // unit normal, from j to i
  T xi;          // overlap R_i + R_j - |r_i - r_j| > 0; 0 for a listed pair not touching
  T r_star;      // R_i R_j / (R_i + R_j)
  V3<T> v_rel;   // velocity of i relative to j at the contact point
  T m_star = 0;  // m_i m_j / (m_i + m_j) of the bodies (m_i for a wall); only where Law::kNeedsMass
};
using ContactGeometry = ContactGeometryT<Scalar>;

// The incremental tangential spring with damping and a Coulomb cap, shared by
// the laws: the stored spring is kept in the current tangent plane
// (projected and rescaled to its length: a contact turning as a rigid pair
// keeps its spring), incremented by -k_t dt v_t (`kt_dt` = k_t dt), the
// force spring - c_t v_t capped at mu F_n (`cap`), and the spring reset on
// sliding consistently with the cap (Luding 2008, eq. 17). Written with
// selects, not branches, so that the loop over pairs vectorises.
template <class T>
[[gnu::always_inline]] inline V3<T> tangential_force(const V3<T>& n, const V3<T>& vt, T kt_dt, T c_t, T cap,
                                                     V3<T>& spring) {
  const T len2 = spring.squaredNorm();
  spring -= spring.dot(n) * n;
  const T proj2 = spring.squaredNorm();
  // (Divisions by a safe denominator, so that no lane divides by zero and
  // they vectorise without masks.)
  const T rescale = std::sqrt(len2 / (proj2 > 0 ? proj2 : T(1)));
  spring *= proj2 > 0 ? rescale : T(1);
  spring -= kt_dt * vt;
  const V3<T> damp = -c_t * vt;
  V3<T> ft = spring + damp;
  const T ft2 = ft.squaredNorm();
  const bool slide = ft2 > cap * cap;
  const T shrink = cap / std::sqrt(slide ? ft2 : T(1));
  ft *= slide ? shrink : T(1);
  spring = select(slide, V3<T>(ft - damp), spring);
  return ft;
}

// Force on sphere i (j gets the opposite); finite and zero at xi = 0, with
// the spring reset there (the pair loop evaluates it for every listed pair
// and keeps the result only where they touch). `spring` is the stored Mindlin
// spring of the pair: projected onto the current tangent plane and rescaled
// to its length, incremented, and reset on sliding here. Friction=false ignores and leaves it at zero.
template <bool Friction, bool Damping, class T>
[[gnu::always_inline]] inline V3<T> contact_force(const PairMaterial& m, const ContactGeometryT<T>& c, T dt,
                                                  V3<T>& spring) {
  // One square root: k sqrt(xi) = 4/3 E* sqrt(R* xi), as k is linear in sqrt(R*).
  const T sqrt_rxi = std::sqrt(c.r_star * c.xi);
  const T k_sqrt_xi = hertz_stiffness(T(m.e_star), sqrt_rxi);
  const T vn = c.v_rel.dot(c.n);  // = -d(xi)/dt
  // Damped Hertz force F_n = k xi^(3/2) + 3/2 A_n k sqrt(xi) dxi/dt
  //                        = k sqrt(xi) (xi + 3/2 A_n dxi/dt): paper Eq. (1),
  // Brilliantov, Spahn, Hertzsch & Poeschel 1996 (PRE 53, 5382).
  T fn = c.xi;
  if constexpr (Damping) fn -= T(1.5) * T(m.a_n) * vn;
  fn *= k_sqrt_xi;
  fn = fn > 0 ? fn : T(0);  // no attraction (as fmax: inline, not a libm call)
  V3<T> f = fn * c.n;
  if constexpr (Friction) {
    // Tangential force, paper Eq. (4): the incremental Mindlin no-slip
    // spring ∫ 8 G* sqrt(R* xi) ds (Mindlin 1949; Di Renzo & Di Maio 2004)
    // plus the damping A_t sqrt(R* xi) v_t (Parteli & Poeschel 2016), capped
    // by Coulomb, |F_t| <= mu F_n.
    const V3<T> vt = c.v_rel - vn * c.n;
    f += tangential_force(c.n, vt, T(8) * T(m.g_star) * sqrt_rxi * dt, T(m.a_t) * sqrt_rxi, T(m.mu) * fn,
                          spring);
  }
  return f;
}

// The Hertz-Mindlin law of SPEC §2 (contact_force) as an evaluator, of a
// sphere of material a against one of b (mix). Each law has `pick`: c ? x : y
// constant by constant (selects, so that a loop over pairs that picks the
// walls' law for some vectorises).
struct HertzMindlin {
  static constexpr bool kNeedsMass = false;
  PairMaterial m;
  explicit HertzMindlin(const Material& mat) : HertzMindlin(mat, mat) {}
  HertzMindlin(const Material& a, const Material& b) : m(mix(a, b)) {}
  [[gnu::always_inline]] static HertzMindlin pick(bool c, const HertzMindlin& x, const HertzMindlin& y) {
    HertzMindlin r = y;
    r.m = {c ? x.m.e_star : y.m.e_star, c ? x.m.g_star : y.m.g_star, c ? x.m.a_n : y.m.a_n,
           c ? x.m.a_t : y.m.a_t, c ? x.m.mu : y.m.mu};
    return r;
  }
  template <bool Friction, bool Damping, class T>
  [[gnu::always_inline]] V3<T> force(const ContactGeometryT<T>& c, T dt, V3<T>& spring) const {
    return contact_force<Friction, Damping>(m, c, dt, spring);
  }
  // The elastic Hertz potential 2/5 k xi^(5/2) (paper Eq. (1) without damping).
  Scalar energy(Scalar r_star, Scalar xi) const {
    return 0.4 * hertz_stiffness(m.e_star, std::sqrt(r_star)) * std::pow(xi, 2.5);
  }
  // (1/2) m* v^2 = (2/5) k xi_max^(5/2).
  Scalar impact_overlap(Scalar m_star, Scalar r_star, Scalar v) const {
    return std::pow(5 * m_star * v * v / (4 * hertz_stiffness(m.e_star, std::sqrt(r_star))), 0.4);
  }
  Scalar contact_time(Scalar m_star, Scalar r_star, Scalar v) const {
    return hertz_contact_time(m_star, r_star, m.e_star, v);
  }
  StepBound step_bound(Scalar m_star, Scalar r_star, Scalar xi) const {
    return pair_step_bound(m, m_star, r_star, xi);
  }
};

// A linear spring-dashpot (Cundall & Strack 1979), not the paper's law: a
// common DEM reference, with the damping and tangential constants of
// Silbert et al. 2001 (PRE 64, 051302) and LAMMPS gran/hooke/history:
//   F_n = max(0, k_n xi + gamma_n dxi/dt),  gamma_n = 2 beta sqrt(m* k_n),
//   beta = -ln e / sqrt(pi^2 + ln^2 e),
// so that an impact restitutes e whatever the pair's mass (for the dashpot
// without the cap F_n >= 0; with it slightly more, Schwager & Poeschel 2007),
// and the tangential spring k_t = 2/7 k_n with damping gamma_t = gamma_n / 2,
// capped by mu F_n (tangential_force). k_n, e and mu are properties of the
// contact: against material b, b's (a particle on a wall takes the walls').
struct LinearSpringDashpot {
  static constexpr bool kNeedsMass = true;
  Scalar k_n, k_t, beta, mu;
  explicit LinearSpringDashpot(const Material& mat) : LinearSpringDashpot(mat, mat) {}
  LinearSpringDashpot(const Material&, const Material& b)
      : k_n(b.stiffness),
        k_t(2.0 / 7.0 * b.stiffness),
        beta(-std::log(b.restitution) /
             std::sqrt(kPi * kPi + std::log(b.restitution) * std::log(b.restitution))),
        mu(b.friction) {}
  [[gnu::always_inline]] static LinearSpringDashpot pick(bool c, const LinearSpringDashpot& x,
                                                         const LinearSpringDashpot& y) {
    LinearSpringDashpot r = y;
    r.k_n = c ? x.k_n : y.k_n;
    r.k_t = c ? x.k_t : y.k_t;
    r.beta = c ? x.beta : y.beta;
    r.mu = c ? x.mu : y.mu;
    return r;
  }
  template <bool Friction, bool Damping, class T>
  [[gnu::always_inline]] V3<T> force(const ContactGeometryT<T>& c, T dt, V3<T>& spring) const {
    const T vn = c.v_rel.dot(c.n);  // = -d(xi)/dt
    T fn = T(k_n) * c.xi;
    T gamma = 0;
    if constexpr (Damping) {
      gamma = T(2) * T(beta) * std::sqrt(c.m_star * T(k_n));
      fn -= gamma * vn;
    }
    fn = fn > 0 ? fn : T(0);
    V3<T> f = fn * c.n;
    if constexpr (Friction)
      f += tangential_force(c.n, V3<T>(c.v_rel - vn * c.n), T(k_t) * dt, T(0.5) * gamma, T(mu) * fn, spring);
    return f;
  }
  Scalar energy(Scalar, Scalar xi) const { return 0.5 * k_n * xi * xi; }
  Scalar impact_overlap(Scalar m_star, Scalar, Scalar v) const { return v * std::sqrt(m_star / k_n); }
  // Half a period of the undamped spring, pi sqrt(m* / k_n), at any speed.
  Scalar contact_time(Scalar m_star, Scalar, Scalar) const { return kPi * std::sqrt(m_star / k_n); }
  // As pair_step_bound: omega^2 = k_n / m*, damping rate gamma_n / m* = 2 beta omega.
  StepBound step_bound(Scalar m_star, Scalar, Scalar) const {
    StepBound b;
    b.omega = std::sqrt(k_n / m_star);
    b.gamma = 2 * beta * b.omega;
    b.damping_limited = b.gamma > b.omega;
    b.dt = 1 / std::fmax(b.omega, b.gamma);
    return b;
  }
};

// f(law) with the evaluator of a.law for a sphere of a against one of b.
template <class F>
decltype(auto) with_law(const Material& a, const Material& b, F&& f) {
  if (a.law == ContactLaw::linear) return f(LinearSpringDashpot(a, b));
  return f(HertzMindlin(a, b));
}
template <class F>
decltype(auto) with_law(const Material& m, F&& f) {
  return with_law(m, m, std::forward<F>(f));
}

}  // namespace lsc
