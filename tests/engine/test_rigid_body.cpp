// Rods: inertia of the sphere chain against the closed form, and the
// torque-free symmetric top against Euler's solution.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/engine/simulation.hpp"

using namespace lsc;

TEST(RigidBody, ChainInertiaMatchesClosedForm) {
  for (int ar : {1, 2, 3, 5, 8}) {
    State s;
    std::vector<Vec3> off;
    std::vector<Scalar> rad;
    rod_shape(7.6e-3, ar, off, rad);
    // Random orientation: moments are frame independent.
    const Quat q = Quat(0.3, -0.5, 0.2, 0.8).normalized();
    add_body(s, Vec3::Zero(), q, off, rad, 850.0);
    const double r = 7.6e-3 / std::cbrt(static_cast<double>(ar)) / 2;
    const double ms = 850.0 * 4.0 / 3.0 * M_PI * r * r * r;
    // Sum of z_k^2 for centres 2r apart about the middle: 4 r^2 n (n^2 - 1) / 12.
    const double z2 = 4 * r * r * ar * (ar * ar - 1) / 12.0;
    const double axial = ar * 0.4 * ms * r * r;
    const double transverse = axial + ms * z2;
    const Vec3 I = s.bodies.inertia[0];
    EXPECT_NEAR(s.bodies.mass[0], ar * ms, 1e-12 * ar * ms);
    // Rod volume = volume of the equivalent sphere.
    EXPECT_NEAR(s.bodies.mass[0], 850.0 * M_PI / 6 * std::pow(7.6e-3, 3), 1e-12);
    std::array<double, 3> m{I[0], I[1], I[2]};
    std::sort(m.begin(), m.end());
    EXPECT_NEAR(m[0], axial, 1e-12 * transverse);
    EXPECT_NEAR(m[1], ar == 1 ? axial : transverse, 1e-12 * transverse);
    EXPECT_NEAR(m[2], ar == 1 ? axial : transverse, 1e-12 * transverse);
    // The rod axis in the world is q * z.
    const Vec3 axis = (s.spheres.x[ar - 1] - s.spheres.x[0]);
    if (ar > 1) {
      EXPECT_NEAR(std::abs(axis.normalized().dot(q * Vec3::UnitZ())), 1.0, 1e-12);
    }
  }
}

TEST(RigidBody, SymmetricTopPrecessesAtTheoreticalRate) {
  State s;
  s.domain.lo = Vec3::Constant(-1);
  s.domain.hi = Vec3::Constant(1);
  s.domain.periodic = {false, false, false};
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  rod_shape(7.6e-3, 5, off, rad);
  add_body(s, Vec3::Zero(), Quat::Identity(), off, rad, 850.0);
  const Vec3 I = s.bodies.inertia[0];  // (I1, I1, I3): axis along body z
  ASSERT_NEAR(I[0], I[1], 1e-15);
  // Angular velocity with a spin about the axis and a transverse part.
  const Vec3 w_body(3.0, 0.0, 40.0);
  s.bodies.w[0] = s.bodies.q[0] * w_body;
  const Vec3 L = s.bodies.q[0] * I.cwiseProduct(w_body);
  s.gravity = Vec3::Zero();
  const double dt = 2e-5;
  Simulation sim(s, dt, 1e-3);
  // Euler: in the body frame w_perp rotates at Omega = (I3 - I1)/I1 w3; in
  // the world the axis precesses about L at |L| / I1.
  const double precession = L.norm() / I[0];
  const Vec3 lhat = L.normalized();
  auto axis_angle = [&] {
    const Vec3 a = s.bodies.q[0] * Vec3::UnitZ();
    const Vec3 p = a - a.dot(lhat) * lhat;
    const Vec3 e1 = (Vec3::UnitX() - Vec3::UnitX().dot(lhat) * lhat).normalized();
    const Vec3 e2 = lhat.cross(e1);
    return std::atan2(p.dot(e2), p.dot(e1));
  };
  double last = axis_angle(), total = 0;
  const int steps = 50000;
  for (int n = 0; n < steps / 100; ++n) {
    sim.run(100);
    const double a = axis_angle();
    total += std::remainder(a - last, 2 * M_PI);
    last = a;
    EXPECT_NEAR(s.bodies.q[0].norm(), 1.0, 1e-12);
  }
  const double rate = total / (steps * dt);
  EXPECT_NEAR(rate / precession, 1.0, 1e-4);
  // Angular momentum and energy are conserved by the split.
  const Vec3 L_end = s.bodies.q[0] * I.cwiseProduct(s.bodies.q[0].conjugate() * s.bodies.w[0]);
  EXPECT_LT((L_end - L).norm(), 1e-9 * L.norm());
  const double e0 = 0.5 * w_body.dot(I.cwiseProduct(w_body));
  EXPECT_NEAR(sim.kinetic_energy() / e0, 1.0, 1e-6);  // bounded splitting error
}

// The vectorised loop over bodies gives each body the bits it gets alone
// (the scalar remainder), wherever it falls in a vector: a thread's range
// of bodies may start anywhere, so the results must not depend on it. And
// it conserves |pi| and |q| and leaves a body with zero inverse moments
// and a unit orientation (a wall sphere) as it was (an orientation not of
// unit length to the last bit would only be renormalised).
TEST(RigidBody, FreeRotationOfManyBodiesEqualsOneAtATime) {
  std::mt19937_64 rng(5);
  std::normal_distribution<Scalar> g(0, 1);
  const int n = 37;
  std::vector<Quat> q(n);
  std::vector<Vec3> pi(n), inv(n);
  for (int k = 0; k < n; ++k) {
    q[k] = Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
    pi[k] = 1e-6 * Vec3(g(rng), g(rng), g(rng));
    inv[k] = Vec3(1 + std::abs(g(rng)), 1 + std::abs(g(rng)), 3 + std::abs(g(rng))) * 1e5;
  }
  inv[7].setZero();  // a wall sphere: unit orientation, no angular momentum
  q[7] = Quat::Identity();
  pi[7].setZero();
  const Scalar dt = 2e-5;
  for (int start : {0, 1, 3, 5}) {
    std::vector<Quat> qa = q, qb = q;
    std::vector<Vec3> pa = pi, pb = pi;
    rotate_free(qa.data() + start, pa.data() + start, inv.data() + start, n - start, dt);
    for (int k = start; k < n; ++k) {
      rotate_free(&qb[k], &pb[k], &inv[k], 1, dt);
      EXPECT_EQ(qa[k].coeffs(), qb[k].coeffs()) << "body " << k << " from " << start;
      EXPECT_EQ(pa[k], pb[k]) << "body " << k << " from " << start;
      EXPECT_NEAR(pa[k].norm(), pi[k].norm(), 1e-14 * pi[k].norm() + 1e-30);
      EXPECT_NEAR(qa[k].norm(), 1, 1e-15);
    }
  }
  std::vector<Quat> qw = q;
  std::vector<Vec3> pw = pi;
  rotate_free(qw.data(), pw.data(), inv.data(), n, dt);
  EXPECT_EQ(qw[7].coeffs(), q[7].coeffs());
}
