#include "libcommon/engine/rigid_body.hpp"

#include <cmath>

namespace lsc {

void rod_shape(Scalar d_eq, int aspect_ratio, std::vector<Vec3>& offsets, std::vector<Scalar>& radii) {
  if (aspect_ratio < 1) throw Error("rod_shape: aspect ratio must be >= 1");
  const Scalar d = d_eq / std::cbrt(static_cast<Scalar>(aspect_ratio));  // equal-volume sphere diameter
  offsets.clear();
  radii.assign(aspect_ratio, d / 2);
  for (int k = 0; k < aspect_ratio; ++k) offsets.emplace_back(0, 0, (k - 0.5 * (aspect_ratio - 1)) * d);
}

namespace {
// Free rotation about principal axis A by the angle phi it turns in time h,
// phi = h pi_A / I_A. The half-angle rotation is the Cayley form with
// t = phi / 4: cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2), i.e. an exact
// rotation by 4 atan(phi/4) = phi - phi^3/48 + ...: no trigonometry, still
// orthogonal, odd in h (time reversible) and a function of the conserved
// pi_A only (each sub-step stays the exact flow of a modified Hamiltonian).
template <int A>
inline void rotate_axis(Quat& q, Vec3& pi, const Vec3& inertia, Scalar h) {
  const Scalar t = 0.25 * h * pi[A] / inertia[A];
  const Scalar inv = 1 / (1 + t * t);
  const Scalar ch = (1 - t * t) * inv, sh = 2 * t * inv;  // cos, sin of the half angle
  const Scalar c = ch * ch - sh * sh, s = 2 * sh * ch;    // cos, sin of the angle
  // The body turns by +angle about A; seen from the body, pi turns by -angle.
  constexpr int B = (A + 1) % 3, D = (A + 2) % 3;
  const Scalar pb = pi[B], pd = pi[D];
  pi[B] = c * pb + s * pd;
  pi[D] = -s * pb + c * pd;
  // q <- q * (ch, sh e_A), the Hamilton product written out for an axis.
  const Scalar w = q.w(), qa = q.vec()[A], qb = q.vec()[B], qd = q.vec()[D];
  q.w() = w * ch - qa * sh;
  q.vec()[A] = w * sh + qa * ch;
  q.vec()[B] = qb * ch + qd * sh;
  q.vec()[D] = qd * ch - qb * sh;
}
}  // namespace

void rotate_free(Quat& q, Vec3& pi, const Vec3& inertia, Scalar dt) {
  rotate_axis<0>(q, pi, inertia, 0.5 * dt);
  rotate_axis<1>(q, pi, inertia, 0.5 * dt);
  rotate_axis<2>(q, pi, inertia, dt);
  rotate_axis<1>(q, pi, inertia, 0.5 * dt);
  rotate_axis<0>(q, pi, inertia, 0.5 * dt);
  q.normalize();
}

}  // namespace lsc
