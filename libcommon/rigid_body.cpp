#include "libcommon/rigid_body.hpp"

#include <cmath>

namespace lsc {

void rod_shape(Scalar d_eq, int aspect_ratio, std::vector<Vec3>& offsets,
               std::vector<Scalar>& radii) {
  if (aspect_ratio < 1) throw Error("rod_shape: aspect ratio must be >= 1");
  const Scalar d = d_eq / std::cbrt(static_cast<Scalar>(aspect_ratio));  // equal-volume sphere diameter
  offsets.clear();
  radii.assign(aspect_ratio, d / 2);
  for (int k = 0; k < aspect_ratio; ++k)
    offsets.emplace_back(0, 0, (k - 0.5 * (aspect_ratio - 1)) * d);
}

namespace {
// Free rotation about principal axis a by the angle it turns in time h.
void rotate_axis(int a, Quat& q, Vec3& pi, const Vec3& inertia, Scalar h) {
  const Scalar angle = h * pi[a] / inertia[a];
  const Vec3 axis = Vec3::Unit(a);
  // The body turns by +angle about a; seen from the body, pi turns by -angle.
  pi = Eigen::AngleAxis<Scalar>(-angle, axis) * pi;
  q = q * Quat(Eigen::AngleAxis<Scalar>(angle, axis));
}
}  // namespace

void rotate_free(Quat& q, Vec3& pi, const Vec3& inertia, Scalar dt) {
  rotate_axis(0, q, pi, inertia, 0.5 * dt);
  rotate_axis(1, q, pi, inertia, 0.5 * dt);
  rotate_axis(2, q, pi, inertia, dt);
  rotate_axis(1, q, pi, inertia, 0.5 * dt);
  rotate_axis(0, q, pi, inertia, 0.5 * dt);
  q.normalize();
}

}  // namespace lsc
