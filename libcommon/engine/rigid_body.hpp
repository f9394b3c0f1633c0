// Rigid multi-sphere bodies: the rod shape and the rotation integrator.
#pragma once
#include <cmath>
#include <cstddef>
#include <vector>

#include "libcommon/engine/state.hpp"

namespace lsc {

// The diameter of each of the `aspect_ratio` touching spheres of a rod with
// the volume of a sphere of diameter d_eq: d_eq / AR^(1/3) (SPEC §1; d_eq
// for AR = 1). The one definition (rod_shape, the step bound's smallest
// sphere, the coarse-graining cells).
inline Scalar rod_sphere_diameter(Scalar d_eq, int aspect_ratio) {
  return d_eq / std::cbrt(static_cast<Scalar>(aspect_ratio));
}

// Offsets (body frame, along z, about the centre) and radii of a rod of
// `aspect_ratio` touching spheres with the volume of a sphere of diameter
// d_eq: sphere diameter d_eq / AR^(1/3), centre spacing one sphere diameter
// (SPEC §1). AR = 1 gives one sphere.
void rod_shape(Scalar d_eq, int aspect_ratio, std::vector<Vec3>& offsets, std::vector<Scalar>& radii);

// Torque-free rotation split (Dullweber, Leimkuhler & McLachlan 1997):
// advances orientation q and body-frame angular momentum pi by dt through
// the symmetric sequence of rotations about the principal axes
// x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2), each by the Cayley angle
// 4 atan(omega_a h / 4) (no trigonometric calls). Second order, symplectic,
// keeps |q| = 1 and |pi| exactly, and carries the gyroscopic term.
void rotate_free(Quat& q, Vec3& pi, const Vec3& inertia, Scalar dt);
// The same for bodies 0 .. n-1 of arrays, with the inverse principal moments
// (0 for a body that does not turn): one loop across bodies, vectorised.
void rotate_free(Quat* q, Vec3* pi, const Vec3* inv_inertia, std::ptrdiff_t n, Scalar dt);

}  // namespace lsc
