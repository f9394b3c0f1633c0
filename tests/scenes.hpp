// Small scenes for the engine tests.
#pragma once
#include <random>

#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/engine/state.hpp"

namespace lsc::test {

// A gas of `n` bodies (rods of `ar` spheres, ar = 1: spheres) of equivalent
// diameter in [0.8, 1.2] d at random non-overlapping places in a box of
// side `side`, periodic on all axes, with random velocities of scale v.
inline State random_gas(int n, int ar, Scalar d, Scalar side, Scalar v, unsigned seed,
                        std::array<bool, 3> periodic = {true, true, true}) {
  State s;
  s.domain.lo = Vec3::Zero();
  s.domain.hi = Vec3::Constant(side);
  s.domain.periodic = periodic;
  s.gravity.setZero();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Scalar> u(0, 1);
  std::normal_distribution<Scalar> g(0, 1);
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  int placed = 0, tries = 0;
  while (placed < n) {
    if (++tries > 1000000) throw Error("random_gas: box too small");
    rod_shape(d * (0.8 + 0.4 * u(rng)), ar, off, rad);
    const Vec3 x = Vec3(u(rng), u(rng), u(rng)) * side;
    const Quat q = Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
    // Reject overlaps with every sphere already placed (periodic images).
    bool ok = true;
    for (std::size_t k = 0; k < off.size() && ok; ++k) {
      const Vec3 xk = x + q * off[k];
      for (int a = 0; a < 3; ++a)
        if (!periodic[a] && (xk[a] < rad[k] || xk[a] > side - rad[k])) ok = false;
      for (std::size_t m = 0; m < s.num_spheres() && ok; ++m)
        if (minimum_image(xk - s.spheres.x[m], s.domain).norm() < rad[k] + s.spheres.r[m]) ok = false;
    }
    if (!ok) continue;
    const int32_t b = add_body(s, x, q, off, rad, s.material.density);
    s.bodies.v[b] = v * Vec3(g(rng), g(rng), g(rng));
    s.bodies.w[b] = (v / d) * Vec3(g(rng), g(rng), g(rng));
    ++placed;
  }
  return s;
}

}  // namespace lsc::test
