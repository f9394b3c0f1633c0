#include "libcommon/engine/rigid_body.hpp"

#include <cmath>
#include <cstddef>

namespace lsc {

namespace {
// Free rotation about principal axis A by the angle phi it turns in time h,
// phi = h pi_A / I_A. The half-angle rotation is the Cayley form with
// t = phi / 4: cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2), i.e. an exact
// rotation by 4 atan(phi/4) = phi - phi^3/48 + ...: no trigonometry, still
// orthogonal, odd in h (time reversible) and a function of the conserved
// pi_A only (each sub-step stays the exact flow of a modified Hamiltonian).
// q = (w, v) and pi in scalars, so that a loop over bodies vectorises.
template <int A>
[[gnu::always_inline]] inline void rotate_axis(Scalar& w, Scalar (&v)[3], Scalar (&pi)[3],
                                               const Scalar (&inv_i)[3], Scalar h) {
  const Scalar t = 0.25 * h * pi[A] * inv_i[A];
  const Scalar inv = 1 / (1 + t * t);
  const Scalar ch = (1 - t * t) * inv, sh = 2 * t * inv;  // cos, sin of the half angle
  const Scalar c = ch * ch - sh * sh, s = 2 * sh * ch;    // cos, sin of the angle
  // The body turns by +angle about A; seen from the body, pi turns by -angle.
  constexpr int B = (A + 1) % 3, D = (A + 2) % 3;
  const Scalar pb = pi[B], pd = pi[D];
  pi[B] = c * pb + s * pd;
  pi[D] = -s * pb + c * pd;
  // q <- q * (ch, sh e_A), the Hamilton product written out for an axis.
  const Scalar w0 = w, qa = v[A], qb = v[B], qd = v[D];
  w = w0 * ch - qa * sh;
  v[A] = w0 * sh + qa * ch;
  v[B] = qb * ch + qd * sh;
  v[D] = qd * ch - qb * sh;
}
}  // namespace

void rotate_free(Quat* q, Vec3* pi, const Vec3* inv_inertia, std::ptrdiff_t n, Scalar dt) {
  static_assert(sizeof(Quat) == 4 * sizeof(Scalar), "quaternions are read as (x, y, z, w) scalars");
  Scalar* Q = q->coeffs().data();
  Scalar* P = pi->data();
  const Scalar* I = inv_inertia->data();
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    Scalar v[3] = {Q[4 * k], Q[4 * k + 1], Q[4 * k + 2]}, w = Q[4 * k + 3];
    Scalar p[3] = {P[3 * k], P[3 * k + 1], P[3 * k + 2]};
    const Scalar ii[3] = {I[3 * k], I[3 * k + 1], I[3 * k + 2]};
    rotate_axis<0>(w, v, p, ii, 0.5 * dt);
    rotate_axis<1>(w, v, p, ii, 0.5 * dt);
    rotate_axis<2>(w, v, p, ii, dt);
    rotate_axis<1>(w, v, p, ii, 0.5 * dt);
    rotate_axis<0>(w, v, p, ii, 0.5 * dt);
    const Scalar norm = 1 / std::sqrt(w * w + v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int a = 0; a < 3; ++a) {
      Q[4 * k + a] = v[a] * norm;
      P[3 * k + a] = p[a];
    }
    Q[4 * k + 3] = w * norm;
  }
}

void rotate_free(Quat& q, Vec3& pi, const Vec3& inertia, Scalar dt) {
  const Vec3 inv = inertia.cwiseInverse();
  rotate_free(&q, &pi, &inv, 1, dt);
}

}  // namespace lsc
