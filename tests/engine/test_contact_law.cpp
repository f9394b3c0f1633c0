// The Hertz-Mindlin law against independent calculations: the normal ODE
// integrated to high accuracy here, the Hertz closed form, and the
// stick-slip and oblique-impact relations.
#include <gtest/gtest.h>

#include <cmath>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/contact_law.hpp"
#include "libcommon/engine/simulation.hpp"
#include "libcommon/engine/validation.hpp"

using namespace lsc;

namespace {

struct OdeResult {
  double restitution, contact_time;
};

// xi'' = acc(xi, xi') from xi = 0, xi' = v by classical RK4 with the fixed
// step h; the contact ends when xi returns to 0 (end point found by linear
// interpolation).
template <class Acc>
OdeResult integrate_impact(const Acc& acc, double v, double h) {
  double xi = 0, xd = v, t = 0;
  for (;;) {
    const double k1x = xd, k1v = acc(xi, xd);
    const double k2x = xd + 0.5 * h * k1v, k2v = acc(xi + 0.5 * h * k1x, xd + 0.5 * h * k1v);
    const double k3x = xd + 0.5 * h * k2v, k3v = acc(xi + 0.5 * h * k2x, xd + 0.5 * h * k2v);
    const double k4x = xd + h * k3v, k4v = acc(xi + h * k3x, xd + h * k3v);
    const double nxi = xi + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double nxd = xd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (t > 0 && nxi <= 0) {
      const double frac = xi / (xi - nxi);
      return {-(xd + frac * (nxd - xd)) / v, t + frac * h};
    }
    xi = nxi;
    xd = nxd;
    t += h;
  }
}

// m* xi'' = -max(0, k xi^1.5 + 1.5 A_n k sqrt(xi) xi') from xi = 0, xi' = v,
// with a tiny step.
OdeResult integrate_normal_ode(double m, double k, double an, double v) {
  auto acc = [&](double xi, double xd) {
    if (xi <= 0) return 0.0;
    const double f = k * std::pow(xi, 1.5) + 1.5 * an * k * std::sqrt(xi) * xd;
    return -std::max(0.0, f) / m;
  };
  const double xi_max = std::pow(5 * m * v * v / (4 * k), 0.4);
  return integrate_impact(acc, v, xi_max / v / 20000);
}

CollisionSetup setup(double r, double an, double v) {
  CollisionSetup c;
  c.radius = r;
  c.material.damping = an;
  c.speed = v;
  return c;
}

double effective_mass(const CollisionSetup& c) {
  return 0.5 * c.material.density * 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
}
double stiffness(const CollisionSetup& c) {
  const double e_star = c.material.youngs / (2 * (1 - c.material.poisson * c.material.poisson));
  return 4.0 / 3.0 * e_star * std::sqrt(c.radius / 2);
}

}  // namespace

class NormalLaw : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(NormalLaw, RestitutionAndDurationMatchIndependentOde) {
  const auto [r, an, v] = GetParam();
  CollisionSetup c = setup(r, an, v);
  const OdeResult ode = integrate_normal_ode(effective_mass(c), stiffness(c), an, v);
  c.dt = ode.contact_time / 2000;
  const CollisionResult sim = simulate_collision(c);
  EXPECT_NEAR(sim.restitution, ode.restitution, 2e-4) << "R=" << r << " An=" << an << " v=" << v;
  EXPECT_NEAR(sim.contact_time / ode.contact_time, 1.0, 2e-4);
}

INSTANTIATE_TEST_SUITE_P(Range, NormalLaw,
                         ::testing::Combine(::testing::Values(1e-3, 2.5e-3, 5e-3),
                                            ::testing::Values(0.0, 1e-5, 6e-5, 2e-4),
                                            ::testing::Values(0.1, 2.0, 5.0)));

// The mixed-precision kernel (pair forces in float) against the same ODE at
// the same step, over the range of the double test: float's rounding of
// the overlap moves neither the restitution nor the contact time beyond
// the step's own error, for both laws.
TEST(NormalLaw, TheMixedPrecisionKernelResolvesTheImpactAsDoubleDoes) {
  for (double r : {1e-3, 5e-3})
    for (double an : {0.0, 6e-5})
      for (double v : {0.1, 5.0}) {
        CollisionSetup c = setup(r, an, v);
        const OdeResult ode = integrate_normal_ode(effective_mass(c), stiffness(c), an, v);
        c.dt = ode.contact_time / 2000;
        c.mixed_precision = true;
        const CollisionResult sim = simulate_collision(c);
        EXPECT_NEAR(sim.restitution, ode.restitution, 2e-4) << "R=" << r << " An=" << an << " v=" << v;
        EXPECT_NEAR(sim.contact_time / ode.contact_time, 1.0, 2e-4)
            << "R=" << r << " An=" << an << " v=" << v;
      }
}

TEST(NormalLaw, SpecCaseRestitution) {
  // SPEC: A_n = 6e-5 s, R = 2.5 mm, E = 10 MPa, 2 m/s between two free spheres.
  CollisionSetup c = setup(2.5e-3, 6e-5, 2.0);
  const OdeResult ode = integrate_normal_ode(effective_mass(c), stiffness(c), 6e-5, 2.0);
  c.dt = ode.contact_time / 2000;
  const CollisionResult sim = simulate_collision(c);
  EXPECT_NEAR(sim.restitution, ode.restitution, 2e-4);
  // The restitution of this pair impact lies near the paper's 0.4.
  EXPECT_GT(sim.restitution, 0.35);
  EXPECT_LT(sim.restitution, 0.45);
}

// A particle on a fixed wall sphere of another material and radius (the
// impact the step-accuracy line adds where the walls differ): the reduced
// mass is the particle's, E* mixes both materials (paper Eq. (3)), R* both
// radii and A_n is the wall's (mix), all written out here.
TEST(NormalLaw, ImpactOnAWallSphereOfAnotherMaterialMatchesTheOde) {
  for (double ew : {1e7, 1e8})
    for (double an : {0.0, 6e-5}) {
      CollisionSetup c = setup(2.5e-3, 3e-5, 1.0);
      Material w = c.material;
      w.youngs = ew;
      w.poisson = 0.3;
      w.damping = an;
      c.wall = w;
      c.wall_radius = 4e-3;
      const Material& p = c.material;
      const double m = 2 * effective_mass(c);  // the particle's own mass
      const double e_star = 1 / ((1 - p.poisson * p.poisson) / p.youngs + (1 - 0.09) / ew);
      const double r_star = 2.5e-3 * 4e-3 / 6.5e-3;
      const OdeResult ode = integrate_normal_ode(m, 4.0 / 3.0 * e_star * std::sqrt(r_star), an, 1.0);
      c.dt = ode.contact_time / 2000;
      const CollisionResult sim = simulate_collision(c);
      EXPECT_NEAR(sim.restitution, ode.restitution, 2e-4) << "E_w=" << ew << " A_n=" << an;
      EXPECT_NEAR(sim.contact_time / ode.contact_time, 1.0, 2e-4) << "E_w=" << ew << " A_n=" << an;
    }
}

TEST(NormalLaw, ElasticContactTimeIsHertz) {
  for (double v : {0.05, 1.0, 4.0}) {
    CollisionSetup c = setup(2.5e-3, 0.0, v);
    const double m = effective_mass(c), k = stiffness(c);
    // t_c = 2 (xi_max / v) * (2/5) B(2/5, 1/2), xi_max = (5 m v^2 / 4k)^(2/5).
    const double xi_max = std::pow(5 * m * v * v / (4 * k), 0.4);
    const double beta = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    const double tc = 2 * xi_max / v * 0.4 * beta;
    c.dt = tc / 4000;
    const CollisionResult sim = simulate_collision(c);
    EXPECT_NEAR(sim.contact_time / tc, 1.0, 1e-5) << "v=" << v;
    EXPECT_NEAR(sim.max_overlap / xi_max, 1.0, 1e-5);
    EXPECT_NEAR(sim.restitution, 1.0, 1e-6);
    EXPECT_NEAR(hertz_contact_time(m, 2.5e-3 / 2, k / (4.0 / 3.0 * std::sqrt(2.5e-3 / 2)), v) / tc, 1.0,
                1e-9);
  }
}

TEST(TangentialLaw, StickThenSlideAtExactlyMuFn) {
  Material mat;
  mat.friction = 0.3;
  const PairMaterial pm = mix(mat, mat);
  ContactGeometry c{Vec3(0, 0, 1), 1e-4, 1.25e-3, Vec3(0.01, 0, 0)};
  const double dt = 1e-6;
  Vec3 spring = Vec3::Zero();
  const double fn = 4.0 / 3.0 * pm.e_star * std::sqrt(c.r_star) * std::pow(c.xi, 1.5);
  const double kt = 8 * pm.g_star * std::sqrt(c.r_star * c.xi);
  const double damp = pm.a_t * std::sqrt(c.r_star * c.xi) * 0.01;
  int stick_steps = 0;
  bool slid = false;
  for (int n = 1; n <= 20000; ++n) {
    const Vec3 f = contact_force<true, false>(pm, c, dt, spring);
    const double ft = std::hypot(f.x(), f.y());
    EXPECT_NEAR(f.z(), fn, 1e-12 * fn);  // no damping: normal force is pure Hertz
    EXPECT_LE(f.x(), 0.0);               // opposes the sliding direction
    const double stick = kt * 0.01 * dt * n + damp;
    if (!slid && stick < mat.friction * fn) {
      EXPECT_NEAR(ft, stick, 1e-9 * stick);  // linear spring build-up
      ++stick_steps;
    } else {
      slid = true;
      EXPECT_NEAR(ft, mat.friction * fn, 1e-12 * fn);
    }
  }
  EXPECT_GT(stick_steps, 10);
  EXPECT_TRUE(slid);
}

TEST(TangentialLaw, SpringStaysTangentAndBoundedAsContactRotates) {
  Material mat;
  mat.friction = 0.5;
  const PairMaterial pm = mix(mat, mat);
  Vec3 spring = Vec3::Zero();
  const double dt = 1e-6;
  // The normal turns steadily about z while the pair slides tangentially.
  for (int n = 0; n < 5000; ++n) {
    const double a = 1e-3 * n;
    ContactGeometry c{Vec3(std::cos(a), std::sin(a), 0), 5e-5, 1e-3,
                      Vec3(-std::sin(a), std::cos(a), 0.5) * 0.02};
    const Vec3 f = contact_force<true, true>(pm, c, dt, spring);
    EXPECT_NEAR(spring.dot(c.n), 0.0, 1e-12 * (1 + spring.norm()));
    const double fn = f.dot(c.n);
    const double damp = pm.a_t * std::sqrt(c.r_star * c.xi) * (c.v_rel - c.v_rel.dot(c.n) * c.n).norm();
    EXPECT_LE(spring.norm(), mat.friction * fn + damp + 1e-12);
    EXPECT_LE((f - fn * c.n).norm(), mat.friction * fn * (1 + 1e-12));
  }
}

TEST(TangentialLaw, RigidRotationOfThePairRotatesTheForce) {
  Material mat;
  const PairMaterial pm = mix(mat, mat);
  const Quat rot(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  ContactGeometry a{Vec3(0, 0, 1), 1e-4, 1e-3, Vec3(0.01, -0.02, -0.1)};
  ContactGeometry b{rot * a.n, a.xi, a.r_star, rot * a.v_rel};
  Vec3 sa = Vec3(1e-3, 2e-3, 0), sb = rot * sa;
  for (int n = 0; n < 10; ++n) {
    const Vec3 fa = contact_force<true, true>(pm, a, 1e-6, sa);
    const Vec3 fb = contact_force<true, true>(pm, b, 1e-6, sb);
    EXPECT_LT((rot * fa - fb).norm(), 1e-12 * fa.norm());
  }
}

TEST(TangentialLaw, ObliqueSlidingImpactMatchesImpulseBalance) {
  // Sliding throughout: tangential impulse = mu * normal impulse, so the
  // contact-point tangential speed of two solid spheres drops by
  // 7/2 mu (1 + e) v_n (impulse on both spheres, lever arm R, I = 2/5 m R^2).
  // A stiff elastic material keeps the overlap (and the turn of the normal
  // during the contact, which the balance neglects) small: xi_max/R ~ 4e-5;
  // what is left of that turn is below 1 % (a missing rotational share, 2/7,
  // or a wrong cap would be far outside).
  CollisionSetup c = setup(2.5e-3, 0.0, std::hypot(0.05, 0.1));
  c.material.youngs = 1e12;
  c.friction = true;
  c.material.friction = 0.1;
  c.angle_deg = std::atan2(0.1, 0.05) * 180 / M_PI;
  const CollisionResult coarse = simulate_collision(c);
  c.dt = coarse.contact_time / 2000;
  const CollisionResult r = simulate_collision(c);
  const double drop = 3.5 * 0.1 * (1 + r.restitution) * 0.05 / 0.1;
  ASSERT_LT(drop, 0.9);  // the contact point keeps sliding
  EXPECT_NEAR((1 - r.tangential_ratio) / drop, 1.0, 1e-2);
  // The spin is the tangential impulse mu J_n times R over I, for each sphere.
  const double m = 850.0 * 4.0 / 3.0 * M_PI * std::pow(2.5e-3, 3);
  const double jn = 0.5 * m * (1 + r.restitution) * 0.05;
  EXPECT_NEAR(r.spin / (0.1 * jn * 2.5e-3 / (0.4 * m * 2.5e-3 * 2.5e-3)), 1.0, 1e-2);
}

// The velocities the damping sees at a step's end: predicted with the old
// forces (the default) against the half-step ones. Against the independent
// ODE, the half-step scheme's contact-time error falls only as dt (about 2x
// per halving of the step), and the predicted one's is several times smaller
// at every step. (The restitution converges irregularly in both: its error
// is dominated by where in a step the contact begins.)
TEST(NormalLaw, PredictedDampingVelocityResolvesTheContactTime) {
  CollisionSetup c = setup(2.5e-3, 6e-5, 0.5);
  const OdeResult ode = integrate_normal_ode(effective_mass(c), stiffness(c), 6e-5, 0.5);
  auto error = [&](bool predicted, double steps) {
    c.predicted_velocities = predicted;
    c.dt = ode.contact_time / steps;
    return std::abs(simulate_collision(c).contact_time / ode.contact_time - 1);
  };
  for (double n : {20.0, 40.0, 80.0}) {
    const double h = error(false, n), h2 = error(false, 2 * n), p = error(true, n);
    EXPECT_GT(h / h2, 1.6) << n << " steps";
    EXPECT_LT(h / h2, 2.6) << n << " steps";
    EXPECT_LT(3 * p, h) << n << " steps";
  }
}

// ---- The linear spring-dashpot (contact_law.hpp), against the same kinds
// of independent calculation.

namespace {

// m* xi'' = -max(0, k xi + gamma xi') from xi = 0, xi' = v (integrate_impact, tiny step),
// gamma = 2 beta sqrt(m* k), beta = -ln e / sqrt(pi^2 + ln^2 e); `cap`
// false integrates the dashpot that may pull, whose restitution is e.
OdeResult integrate_linear_ode(double m, double k, double e, double v, bool cap = true) {
  const double beta = -std::log(e) / std::sqrt(M_PI * M_PI + std::log(e) * std::log(e));
  const double gamma = 2 * beta * std::sqrt(m * k);
  auto acc = [&](double xi, double xd) {
    if (xi <= 0) return 0.0;
    const double f = k * xi + gamma * xd;
    return -(cap ? std::max(0.0, f) : f) / m;
  };
  return integrate_impact(acc, v, M_PI * std::sqrt(m / k) / 20000);
}

CollisionSetup linear_setup(double k, double e, double v) {
  CollisionSetup c = setup(2.5e-3, 0.0, v);
  c.material.law = ContactLaw::linear;
  c.material.stiffness = k;
  c.material.restitution = e;
  return c;
}

}  // namespace

class LinearLaw : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(LinearLaw, RestitutionAndDurationMatchIndependentOde) {
  const auto [k, e, v] = GetParam();
  CollisionSetup c = linear_setup(k, e, v);
  const OdeResult ode = integrate_linear_ode(effective_mass(c), k, e, v);
  // (A finer step than for Hertz: the dashpot's force jumps to gamma v at
  // the touch, which costs ~gamma dt / m* of the restitution, 2e-4 at
  // t_c / 2000.)
  c.dt = ode.contact_time / 20000;
  const CollisionResult sim = simulate_collision(c);
  EXPECT_NEAR(sim.restitution, ode.restitution, 1e-4) << "k=" << k << " e=" << e << " v=" << v;
  EXPECT_NEAR(sim.contact_time / ode.contact_time, 1.0, 1e-4);
  // The cap (no pull) lets the spheres go with more than e (0.47 for 0.4).
  EXPECT_GE(sim.restitution, e - 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Range, LinearLaw,
                         ::testing::Combine(::testing::Values(1e3, 4e3, 1e5),
                                            ::testing::Values(1.0, 0.9, 0.4, 0.1),
                                            ::testing::Values(0.1, 2.0)));

// A particle on a wall sphere of the linear law: k_n and e are the wall's
// (mix), the reduced mass the particle's; against the independent ODE. A
// wall impact needs its step given.
TEST(LinearLaw, ImpactOnAWallSphereTakesTheWallsConstants) {
  CollisionSetup c = linear_setup(4e3, 0.9, 0.5);
  Material w = c.material;
  w.stiffness = 2e4;
  w.restitution = 0.4;
  c.wall = w;
  c.wall_radius = 4e-3;
  EXPECT_THROW(simulate_collision(c), UsageError);  // dt = 0: the default rule is a pair's
  const OdeResult ode = integrate_linear_ode(2 * effective_mass(c), 2e4, 0.4, 0.5);
  c.dt = ode.contact_time / 20000;
  const CollisionResult sim = simulate_collision(c);
  EXPECT_NEAR(sim.restitution, ode.restitution, 1e-4);
  EXPECT_NEAR(sim.contact_time / ode.contact_time, 1.0, 1e-4);
  c.wall_radius = 0;
  EXPECT_THROW(simulate_collision(c), UsageError);
}

TEST(LinearLaw, TheDashpotAloneRestitutesE) {
  // Without the cap the damped oscillator returns with e at any mass: the
  // constant beta is right (the independent ODE, against e itself).
  for (double e : {0.9, 0.4, 0.1})
    for (double m : {1e-5, 1e-3})
      EXPECT_NEAR(integrate_linear_ode(m, 4e3, e, 1.0, false).restitution, e, 5e-5);
}

TEST(LinearLaw, ElasticImpactIsHalfAPeriodAtAnySpeed) {
  for (double v : {0.05, 1.0, 4.0}) {
    CollisionSetup c = linear_setup(4e3, 1.0, v);
    const double m = effective_mass(c), tc = M_PI * std::sqrt(m / 4e3);
    c.dt = tc / 4000;
    const CollisionResult sim = simulate_collision(c);
    EXPECT_NEAR(sim.contact_time / tc, 1.0, 1e-5) << "v=" << v;
    EXPECT_NEAR(sim.max_overlap / (v * std::sqrt(m / 4e3)), 1.0, 1e-5);
    EXPECT_NEAR(sim.restitution, 1.0, 1e-6);
    EXPECT_NEAR(contact_time(c.material, m, 1.25e-3, v) / tc, 1.0, 1e-12);
  }
}

TEST(LinearLaw, ObliqueSlidingImpactMatchesImpulseBalance) {
  // As TangentialLaw.ObliqueSliding…: a stiff elastic spring, sliding throughout.
  CollisionSetup c = linear_setup(1e9, 1.0, std::hypot(0.05, 0.1));
  c.friction = true;
  c.material.friction = 0.1;
  c.angle_deg = std::atan2(0.1, 0.05) * 180 / M_PI;
  const CollisionResult coarse = simulate_collision(c);
  c.dt = coarse.contact_time / 2000;
  const CollisionResult r = simulate_collision(c);
  const double drop = 3.5 * 0.1 * (1 + r.restitution) * 0.05 / 0.1;
  ASSERT_LT(drop, 0.9);
  EXPECT_NEAR((1 - r.tangential_ratio) / drop, 1.0, 1e-2);
}

TEST(LinearLaw, StepBoundIsTheSpringsFrequencyOrTheDashpotsRate) {
  const Material m = linear_setup(4e3, 0.4, 1).material;
  const double ms = 1e-4, omega = std::sqrt(4e3 / ms);
  const StepBound b = step_bound(m, ms, 1e-3, 1e-4);
  const double beta = -std::log(0.4) / std::sqrt(M_PI * M_PI + std::log(0.4) * std::log(0.4));
  EXPECT_NEAR(b.omega, omega, 1e-9 * omega);
  EXPECT_NEAR(b.gamma, 2 * beta * omega, 1e-9 * omega);
  EXPECT_NEAR(b.dt, 1 / omega, 1e-12);
  EXPECT_TRUE(step_bound(linear_setup(4e3, 0.01, 1).material, ms, 1e-3, 1e-4).damping_limited);
}

namespace {
// An empty frictionless box without gravity, 0.2 m wide, not periodic, of
// the linear law with k_n = k and restitution e.
State linear_box(double k, double e) {
  State s;
  s.material.law = ContactLaw::linear;
  s.material.stiffness = k;
  s.material.restitution = e;
  s.material.friction = 0;
  s.domain.lo = Vec3::Constant(-0.1);
  s.domain.hi = Vec3::Constant(0.1);
  s.domain.periodic = {false, false, false};
  s.gravity = Vec3::Zero();
  return s;
}
}  // namespace

// The linear law's damping and contact time take the pair's reduced mass
// from its bodies: a sphere on a wall sphere (infinite mass) has m* = m, a
// rod of three spheres hitting a wall sphere end-on has m* = the rod's mass.
// Elastic, each contact lasts pi sqrt(m* / k_n); damped, it restitutes what
// the ODE at that m* gives (the ODE's restitution depends on m* only through
// the cap, its duration directly).
TEST(LinearLaw, AContactWithAWallOrARodTakesTheBodiesReducedMass) {
  const double k = 4e3, r = 2.5e-3;
  for (int n : {1, 3})
    for (double e : {1.0, 0.4}) {
      State s = linear_box(k, e);
      std::vector<Vec3> off;
      std::vector<double> rad;
      for (int j = 0; j < n; ++j) off.emplace_back((j - 0.5 * (n - 1)) * 2 * r, 0, 0), rad.push_back(r);
      const double gap = 1e-6, v = 0.5;
      // The body along x, its last sphere `gap` from the wall sphere at x = 0.
      const int32_t b = add_body(s, Vec3(-(2 * r + gap) - (n - 1) * r, 0, 0), Quat::Identity(), off, rad,
                                 s.material.density);
      add_wall_sphere(s, Vec3::Zero(), r, Vec3::Zero());
      s.bodies.v[b] = Vec3(v, 0, 0);
      const double m = s.bodies.mass[b];
      const OdeResult ode = integrate_linear_ode(m, k, e, v);
      if (e == 1) EXPECT_NEAR(ode.contact_time / (M_PI * std::sqrt(m / k)), 1.0, 1e-4) << "n=" << n;
      const double dt = ode.contact_time / 20000;
      Simulation sim(s, dt, r);
      auto xi = [&] { return 2 * r - (s.spheres.x[n] - s.spheres.x[n - 1]).norm(); };
      double t_in = -1, t_out = -1, prev = xi();
      for (int step = 0; step < 200000 && t_out < 0; ++step) {
        sim.run(1);
        const double now = xi();
        if (now > 0 && t_in < 0) t_in = s.time - dt * now / (now - prev);
        if (now <= 0 && t_in >= 0) t_out = s.time - dt * now / (now - prev);
        prev = now;
      }
      ASSERT_GT(t_out, 0) << "n=" << n << " e=" << e;
      EXPECT_NEAR((t_out - t_in) / ode.contact_time, 1.0, 2e-4) << "n=" << n << " e=" << e;
      EXPECT_NEAR(-s.bodies.v[b].x() / v, ode.restitution, 2e-4) << "n=" << n << " e=" << e;
    }
}

// The linear law's step bound rests on omega = sqrt(k_n / m*): velocity
// Verlet on a lasting contact (a sphere pressed on a wall sphere, elastic,
// no gravity, started with an overlap) stays bounded for omega dt < 2 and
// grows without bound above it. 1.9 and 2.1 bracket that limit; the bound
// (1 / omega) keeps half of it.
TEST(LinearLaw, VerletOnAContactIsStableBelowTwoOverOmegaAndNotAbove) {
  const double k = 4e3, r = 2.5e-3;
  auto amplitude = [&](double omega_dt) {
    State s = linear_box(k, 1.0);
    const double xi0 = 1e-5;
    const int32_t b =
        add_body(s, Vec3(-(2 * r - xi0), 0, 0), Quat::Identity(), {Vec3::Zero()}, {r}, s.material.density);
    add_wall_sphere(s, Vec3::Zero(), r, Vec3::Zero());
    const double omega = std::sqrt(k / s.bodies.mass[b]);
    EXPECT_NEAR(step_bound(s.material, s.bodies.mass[b], r / 2, xi0).omega, omega, 1e-9 * omega);
    // A spring that would push the sphere off is held by a second wall
    // sphere behind it: the sphere sits between two walls, each pressing.
    add_wall_sphere(s, Vec3(-2 * (2 * r - xi0), 0, 0), r, Vec3::Zero());
    s.bodies.v[b] = Vec3(1e-4, 0, 0);
    Simulation sim(s, omega_dt / omega * std::sqrt(0.5), 0.5 * r);  // two springs: omega sqrt(2)
    double most = 0;
    for (int n = 0; n < 400; ++n) {
      sim.run(1);
      most = std::max(most, std::abs(s.bodies.x[b].x() + (2 * r - xi0)));
    }
    return most;
  };
  const double stable = amplitude(1.9), unstable = amplitude(2.1);
  EXPECT_LT(stable, 1e-5);  // of the order of v / omega, within the overlap
  EXPECT_GT(unstable, 100 * stable);
}

namespace {
struct WallImpact {
  double contact_time;
  Vec3 v, w;  // the sphere's velocity and spin after it
};
// A sphere of radius r and the particles' material p, at v = (vn, vt, 0),
// onto a fixed wall sphere of the same radius (material: the State's
// walls()) at the origin, without gravity, in `steps` steps per contact time
// t_c (the Hertz closed form at the pair's E*, given), until they part.
WallImpact wall_impact(State s, double r, double vn, double vt, double t_c, int steps) {
  s.domain.lo = Vec3::Constant(-0.1);
  s.domain.hi = Vec3::Constant(0.1);
  s.domain.periodic = {false, false, false};
  s.gravity = Vec3::Zero();
  // Centred on the wall sphere in y halfway through the contact: the turn of
  // the normal while the sphere slides across then gives no net y impulse.
  const double gap = 1e-3 * r, y0 = -vt * (gap / vn + t_c / 2);
  const int32_t b =
      add_body(s, Vec3(-2 * r - gap, y0, 0), Quat::Identity(), {Vec3::Zero()}, {r}, s.material.density);
  add_wall_sphere(s, Vec3::Zero(), r, Vec3::Zero());
  s.bodies.v[b] = Vec3(vn, vt, 0);
  const double dt = t_c / steps;
  Simulation sim(s, dt, r);
  auto xi = [&] { return 2 * r - (s.spheres.x[1] - s.spheres.x[0]).norm(); };
  double t_in = -1, t_out = -1, prev = xi();
  for (int step = 0; step < 100 * steps && t_out < 0; ++step) {
    sim.run(1);
    const double now = xi();
    if (now > 0 && t_in < 0) t_in = s.time - dt * now / (now - prev);
    if (now <= 0 && t_in >= 0) t_out = s.time - dt * now / (now - prev);
    prev = now;
  }
  return {t_out > 0 ? t_out - t_in : -1, s.bodies.v[b], s.bodies.w[b]};
}
}  // namespace

// A sphere on a wall sphere of another material (State::wall_material): the
// elastic impact lasts the Hertz time at E* of the two materials (paper
// Eq. 3; m* = m, the wall's mass being infinite), not at the particles' own.
TEST(WallMaterial, AnImpactOnAStifferWallLastsTheHertzTimeOfThePair) {
  const double r = 2.5e-3, v = 0.2;
  State s;
  s.material.damping = 0;
  s.material.friction = 0;
  Material w = s.material;
  w.youngs = 1e8;
  w.poisson = 0.2;
  s.wall_material = w;
  const Material& p = s.material;
  const double e_star = 1 / ((1 - p.poisson * p.poisson) / p.youngs + (1 - w.poisson * w.poisson) / w.youngs);
  const double m = p.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double t_pair = hertz_contact_time(m, r / 2, e_star, v);
  const double t_own = hertz_contact_time(m, r / 2, p.youngs / (2 * (1 - p.poisson * p.poisson)), v);
  ASSERT_LT(t_pair, 0.8 * t_own);
  const WallImpact hit = wall_impact(s, r, v, 0, t_pair, 4000);
  EXPECT_NEAR(hit.contact_time / t_pair, 1.0, 1e-3);
  EXPECT_NEAR(-hit.v.x() / v, 1.0, 1e-3);  // elastic
}

// The walls' friction decides a particle's slide on a wall: particles
// without friction (their own pairs need none) still get mu_w J_n of
// tangential impulse from a wall of mu_w = 0.1 (J_n = 2 m v_n, elastic;
// sliding throughout, as the oblique impact above), and the spin mu_w J_n R / I.
// With the walls of the particles' material the slide is frictionless.
TEST(WallMaterial, TheWallsFrictionActsOnAParticleThatHasNone) {
  const double r = 2.5e-3, vn = 0.05, vt = 0.1, mu_w = 0.1;
  State s;
  s.material.youngs = 1e12;  // a small overlap: the normal turns little during the contact
  s.material.damping = 0;
  s.material.friction = 0;
  const double e_star = s.material.youngs / (2 * (1 - s.material.poisson * s.material.poisson));
  const double m = s.material.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double t_c = hertz_contact_time(m, r / 2, e_star, vn);
  const WallImpact smooth = wall_impact(s, r, vn, vt, t_c, 2000);
  EXPECT_NEAR(smooth.v.y() / vt, 1.0, 1e-4);
  EXPECT_EQ(smooth.w.norm(), 0.0);
  Material w = s.material;
  w.friction = mu_w;
  s.wall_material = w;
  const WallImpact rough = wall_impact(s, r, vn, vt, t_c, 2000);
  const double drop = 2 * mu_w * vn;  // mu_w J_n / m
  ASSERT_LT(3.5 * drop, vt);          // the contact point keeps sliding
  EXPECT_NEAR((vt - rough.v.y()) / drop, 1.0, 1e-2);
  EXPECT_NEAR(std::abs(rough.w.z()) / (mu_w * 2 * m * vn * r / (0.4 * m * r * r)), 1.0, 1e-2);
}
