// Rigid multi-sphere bodies: the rotation integrator (their shapes:
// particle_template.hpp).
#pragma once
#include <cmath>
#include <cstddef>
#include <vector>

#include "libcommon/engine/state.hpp"

namespace lsc {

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
