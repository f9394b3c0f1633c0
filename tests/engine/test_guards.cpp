// What the engine refuses or stops: the time-step bound of the damped Hertz
// contact (checked against an independent linearisation and against the
// elastic contact time), the run guards (NaN, overlap, speed, leaving the
// cell), impacts up to 10 m/s at the default and at the largest accepted
// step that stay bounded and close to the converged restitution, and rod
// contacts that stress the rigid-body code (side by side, crossed, on end,
// across the periodic boundary).
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cmath>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/material.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"
#include "libcommon/engine/simulation.hpp"
#include "libcommon/engine/validation.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "scenes.hpp"

using namespace lsc;

namespace {

Material material(Scalar damping = 6e-5) {
  Material m;
  m.damping = damping;
  return m;
}

// Two spheres of radius R touching with overlap xi, at rest.
State pair_state(Scalar R, Scalar xi) {
  State s;
  s.domain.lo = Vec3::Constant(-10 * R);
  s.domain.hi = Vec3::Constant(10 * R);
  s.domain.periodic = {false, false, false};
  s.gravity.setZero();
  add_body(s, Vec3(-R + xi / 2, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
  add_body(s, Vec3(R - xi / 2, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
  return s;
}

// Runs with guards checked every step; returns the GuardError message ("" if none).
std::string guard_message(State s, Guards g, int steps = 10) {
  g.interval = 1;
  Simulation sim(s, 1e-7, 1e-4);
  sim.set_guards(g);
  try {
    sim.run(steps);
  } catch (const GuardError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StepBound, MatchesTheLinearisedDampedContact) {
  const PairMaterial pm = mix(material(), material());
  const Scalar R = 2e-3, m = 850 * 4.0 / 3.0 * kPi * R * R * R, xi = 1e-4;
  const StepBound b = pair_step_bound(pm, m / 2, R / 2, xi);
  // Independently: the slope of F(xi) = k xi^1.5 by a central difference.
  const Scalar k = 4.0 / 3.0 * pm.e_star * std::sqrt(R / 2), h = 1e-9;
  const Scalar K = k * (std::pow(xi + h, 1.5) - std::pow(xi - h, 1.5)) / (2 * h);
  EXPECT_NEAR(b.omega, std::sqrt(K / (m / 2)), 1e-6 * b.omega);
  EXPECT_NEAR(b.gamma, 6e-5 * K / (m / 2), 1e-6 * b.gamma);
  EXPECT_DOUBLE_EQ(b.dt, 1 / std::max(b.omega, b.gamma));
  EXPECT_FALSE(b.damping_limited);
  // At an elastic impact's largest overlap, 1/omega = t_c / 4.03.
  const Scalar v = 1.0, xi_max = std::pow(5 * (m / 2) * v * v / (4 * k), 0.4);
  const Scalar tc = hertz_contact_time(m / 2, R / 2, pm.e_star, v);
  EXPECT_NEAR(tc * pair_step_bound(pm, m / 2, R / 2, xi_max).omega, 4.03, 0.01);
  // Strong damping makes the damping rate the limit.
  EXPECT_TRUE(pair_step_bound(mix(material(0.01), material(0.01)), m / 2, R / 2, xi).damping_limited);
}

TEST(StepBound, SceneRefusesStepsAndMaterialsAboveIt) {
  SceneConfig c;
  EXPECT_NO_THROW(c.validate());
  const Scalar bound = scene_step_bound(c).bound.dt;
  c.dt = 0.99 * bound;
  EXPECT_NO_THROW(c.validate());
  c.dt = 1.01 * bound;
  EXPECT_THROW(c.validate(), UsageError);
  c.dt = 0;
  c.material.damping = 0.01;  // the blow-up of an A_n = 0.01 s shear: refused up front
  try {
    c.validate();
    FAIL() << "A_n = 0.01 s accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("damping"), std::string::npos) << e.what();
  }
  // The rods' smaller spheres make the bound smaller.
  SceneConfig rods;
  rods.aspect_ratio = 5;
  EXPECT_LT(scene_step_bound(rods).bound.dt, bound);
}

// The step and its bound are planned at the same radii: a state's own
// (its smallest and largest particle spheres, its wall spheres), so that
// the step of a run and the bound it is checked against (and its log
// states) come from one place.
TEST(StepBound, AStatesStepAndBoundComeFromItsOwnRadii) {
  SceneConfig c;
  State s = make_cell(c);
  add_body(s, Vec3(0, 0, 0.05), Quat::Identity(), {Vec3::Zero()}, {3.5e-3}, c.material.density);
  add_body(s, Vec3(0, 0.02, 0.05), Quat::Identity(), {Vec3::Zero()}, {4.1e-3}, c.material.density);
  const StepRadii r = step_radii(c, s);
  EXPECT_EQ(r.smallest, 3.5e-3);
  EXPECT_EQ(r.largest, 4.1e-3);
  EXPECT_EQ(r.wall, c.wall_diameter / 2);
  const TimeStepPlan p = plan_time_step(c, s);
  EXPECT_EQ(p.dt, default_time_step(3.5e-3, c.material, {c.step_rule.reference_speed, steps_per_contact(c)}));
  EXPECT_EQ(p.bound.bound.dt, scene_step_bound(c, r).bound.dt);
  // The settings' radii are the extremes a generated particle can have:
  // 0.8 and 1.2 of the mean radius, a stricter bound than this state's.
  EXPECT_EQ(step_radii(c).smallest, 0.5 * c.mean_diameter * 0.8);
  EXPECT_LT(scene_step_bound(c).bound.dt, p.bound.bound.dt);
  c.dt = 1.01 * p.bound.bound.dt;
  EXPECT_THROW(plan_time_step(c, s), UsageError);
}

// run.max_overlap is one setting for the guard and the bound: the bound is
// the smallest pair's at that overlap (computed here directly), halving the
// accepted overlap raises a damping-limited bound by sqrt(2) (gamma grows
// as sqrt(xi)), and it decides whether the rods' 10 steps per contact (the
// peers' ~2e-5 s) are accepted.
TEST(StepBound, IsEvaluatedAtTheScenesAcceptedOverlap) {
  SceneConfig rods;
  rods.aspect_ratio = 5;
  for (Scalar f : {0.5, 0.25, 0.1}) {
    rods.max_overlap = f;
    const Scalar r = min_sphere_radius(rods), m = 850 * 4.0 / 3.0 * kPi * r * r * r;
    const StepBound pair = pair_step_bound(mix(material(), material()), m / 2, r / 2, f * r);
    EXPECT_DOUBLE_EQ(scene_step_bound(rods).bound.dt, pair.dt) << f;  // the smallest pair limits
    EXPECT_NE(scene_step_bound(rods).describe().find(fmt::format("at {:g} % overlap", f * 100)),
              std::string::npos);
  }
  rods.max_overlap = 0.5;
  const StepBound half = scene_step_bound(rods).bound;
  rods.max_overlap = 0.25;
  const StepBound quarter = scene_step_bound(rods).bound;
  ASSERT_TRUE(half.damping_limited && quarter.damping_limited);
  EXPECT_NEAR(quarter.dt / half.dt, std::sqrt(2.0), 1e-12);
  rods.step_rule.steps_per_contact = 10;
  EXPECT_NO_THROW(rods.validate());
  rods.max_overlap = 0.5;
  EXPECT_THROW(rods.validate(), UsageError);
  for (Scalar bad : {0.0, -0.1, 0.51, std::nan("")}) {
    SceneConfig c;
    c.max_overlap = bad;
    EXPECT_THROW(c.validate(), UsageError) << bad;
  }
}

// The scene's guards stop at its accepted overlap, not at the engine's half
// radius; and a pair of the smallest rod spheres pressed to just under it
// and released at the scene's bound separates without gaining energy (the
// run within the limit is stable by the bound).
TEST(Guards, StopAtTheScenesAcceptedOverlapAndTheBoundHoldsBelowIt) {
  SceneConfig c;
  c.aspect_ratio = 5;
  c.max_overlap = 0.25;
  const Guards g = scene_guards(c);
  EXPECT_EQ(g.max_overlap, 0.25);
  const Scalar R = min_sphere_radius(c);
  Guards plain;  // only the overlap guard: the pair is in open space
  plain.max_overlap = g.max_overlap;
  EXPECT_NE(guard_message(pair_state(R, 0.3 * R), plain, 1).find("overlap"), std::string::npos);
  State s = pair_state(R, 0.24 * R);
  const Scalar dt = scene_step_bound(c).bound.dt;
  const Scalar k = 4.0 / 3.0 * mix(material(), material()).e_star * std::sqrt(R / 2);
  const Scalar stored = 0.4 * k * std::pow(0.24 * R, 2.5);  // elastic energy of the pressed pair
  Simulation sim(s, dt, 1e-4);
  sim.set_guards(plain);
  sim.run(2000);
  const State& out = sim.state();
  const Scalar m = out.bodies.mass[0];
  const Scalar ekin = 0.5 * m * (out.bodies.v[0].squaredNorm() + out.bodies.v[1].squaredNorm());
  EXPECT_GT((out.bodies.x[1] - out.bodies.x[0]).norm(), 2 * R);  // separated
  EXPECT_GT(ekin, 0.0);
  EXPECT_LT(ekin, stored);
}

TEST(Guards, StopOnOverlapNaNSpeedAndLeavingTheCell) {
  const Scalar R = 1e-3;
  Guards g;
  EXPECT_EQ(guard_message(pair_state(R, 0.01 * R), g), "");
  const std::string overlap = guard_message(pair_state(R, 0.6 * R), g, 1);
  EXPECT_NE(overlap.find("overlap"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("t = "), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("likely cause"), std::string::npos) << overlap;
  State nan = pair_state(R, 0.01 * R);
  nan.bodies.v[1].x() = std::nan("");
  EXPECT_NE(guard_message(nan, g).find("NaN"), std::string::npos);
  State fast = pair_state(R, -0.5 * R);
  fast.bodies.v[1] = Vec3(0, 0, 50);
  Guards slow = g;
  slow.max_speed = 10;
  const std::string speed = guard_message(fast, slow);
  EXPECT_NE(speed.find("speed 50"), std::string::npos) << speed;
  EXPECT_NE(speed.find("body 1"), std::string::npos) << speed;
  Guards box = g;
  box.lo = Vec3(-1, -1, -0.5 * R);
  box.hi = Vec3(1, 1, 1);
  State below = pair_state(R, -0.5 * R);
  below.bodies.x[0].z() = -0.6 * R;  // below the floor plane
  EXPECT_NE(guard_message(below, box).find("outside the cell"), std::string::npos);
}

// Head-on and oblique impacts up to 10 m/s, at the default step and at the
// largest step the bound accepts: finite, restitution <= 1, overlap bounded,
// and close to the converged value (dt / 8). Tolerances measured and stated:
// 2 % at the default step; 50 % at the bound, which is a stability bound
// (1/omega at the impact's largest overlap, about t_c / 4), not an accuracy
// one: there the restitution is off by up to 40 %.
TEST(HardCases, ImpactsUpTo10MetresPerSecondStayBounded) {
  for (Scalar v : {0.1, 1.0, 10.0})
    for (Scalar angle : {0.0, 45.0}) {
      CollisionSetup c;
      c.speed = v;
      c.angle_deg = angle;
      c.friction = angle > 0;
      c.material.friction = 0.4;
      const CollisionResult def = simulate_collision(c);
      c.dt = def.dt / 8;
      const CollisionResult fine = simulate_collision(c);
      // The largest accepted step: the bound at this impact (found by refusal).
      Scalar lo = def.dt, hi = 100 * def.dt;
      for (int it = 0; it < 40; ++it) {
        c.dt = std::sqrt(lo * hi);
        try {
          simulate_collision(c);
          lo = c.dt;
        } catch (const UsageError&) {
          hi = c.dt;
        }
      }
      c.dt = lo;
      const CollisionResult big = simulate_collision(c);
      for (const CollisionResult& r : {def, fine, big}) {
        ASSERT_TRUE(std::isfinite(r.restitution)) << v << " " << angle;
        EXPECT_GT(r.restitution, 0) << v << " " << angle << " dt " << r.dt;
        EXPECT_LE(r.restitution, 1) << v << " " << angle << " dt " << r.dt;
        EXPECT_LT(r.max_overlap, 0.5 * c.radius) << v;
      }
      EXPECT_NEAR(def.restitution, fine.restitution, 0.02 * fine.restitution) << v << " " << angle;
      EXPECT_NEAR(big.restitution, fine.restitution, 0.5 * fine.restitution)
          << v << " " << angle << " dt " << big.dt;
    }
}

TEST(HardCases, GrazingContactsNeverPullOrMakeNaN) {
  // A sphere brushing another: overlap -> 0 with a large separating speed,
  // contacts that open and close within one step.
  const Scalar R = 1e-3;
  for (Scalar vy : {0.1, 1.0, 10.0}) {
    State s = pair_state(R, 1e-9 * R);
    s.bodies.v[0] = Vec3(1e-3, vy, 0);  // almost tangential
    s.bodies.v[1] = Vec3(-1e-3, -vy, 0);
    s.material.friction = 0.5;
    Simulation sim(s, 1e-6, 1e-4);
    for (int k = 0; k < 200; ++k) {
      sim.run(1);
      for (const Contact& c : sim.contacts()) {
        ASSERT_TRUE(c.force.allFinite());
        const Vec3 n = (s.spheres.x[c.si] - s.spheres.x[c.sj] - c.shift).normalized();
        EXPECT_GE(c.force.dot(n), 0) << "attractive normal force at vy " << vy;
      }
      ASSERT_TRUE(s.bodies.v[0].allFinite());
    }
  }
}

namespace {

// A box with two rods (AR 5, equivalent diameter 4 mm) placed by their
// centres and orientations, at rest, no gravity; periodic in x only.
struct TwoRods {
  State s;
  Scalar r = 0;
  TwoRods(const Vec3& xa, const Quat& qa, const Vec3& xb, const Quat& qb, Scalar lx = 0.1) {
    s.domain.lo = Vec3(0, -0.05, -0.05);
    s.domain.hi = Vec3(lx, 0.05, 0.05);
    s.domain.periodic = {true, false, false};
    s.gravity.setZero();
    s.material.friction = 0.4;
    std::vector<Vec3> off;
    std::vector<Scalar> rad;
    rod_shape(4e-3, 5, off, rad);
    r = rad[0];
    add_body(s, xa, qa, off, rad, s.material.density);
    add_body(s, xb, qb, off, rad, s.material.density);
  }
};

Quat along(const Vec3& axis) { return Quat::FromTwoVectors(Vec3::UnitZ(), axis); }

// Runs and returns the largest overlap / r seen; checks finiteness and
// that the total momentum is conserved (Newton's third law).
Scalar run_pair(State& s, Scalar r, int steps) {
  Simulation sim(s, 1e-6, 0.5 * r);
  Guards g;
  g.interval = 10;
  sim.set_guards(g);
  Scalar worst = 0;
  auto momentum = [&] { return Vec3(s.bodies.mass[0] * s.bodies.v[0] + s.bodies.mass[1] * s.bodies.v[1]); };
  const Vec3 p0 = momentum();
  for (int k = 0; k < steps; ++k) {
    sim.run(1);
    for (const Contact& c : sim.contacts()) {
      const Scalar d = (s.spheres.x[c.si] - s.spheres.x[c.sj] - c.shift).norm();
      worst = std::max(worst, (2 * r - d) / r);
    }
    if ((momentum() - p0).norm() > 1e-12 * s.bodies.mass[0]) {
      ADD_FAILURE() << "momentum changed at step " << k;
      break;
    }
  }
  EXPECT_TRUE(s.bodies.x[0].allFinite() && s.bodies.x[1].allFinite());
  return worst;
}

}  // namespace

// Two rods side by side along their length: five simultaneous contacts
// between one pair of bodies. They separate symmetrically, without spin.
TEST(HardCases, RodsSideBySideSeparateSymmetrically) {
  TwoRods t(Vec3(0.05, 0, 0), along(Vec3::UnitX()), Vec3(0.05, 0, 0), along(Vec3::UnitX()));
  t.s.bodies.x[1].y() = 2 * t.r * 0.98;  // 1 % of a radius overlap per sphere pair
  update_sphere_positions(t.s);
  {
    Simulation probe(t.s, 1e-6, 0.5 * t.r);
    probe.run(0);
    EXPECT_EQ(probe.contacts().size(), 5u);
  }
  const Scalar worst = run_pair(t.s, t.r, 3000);
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(t.s.bodies.v[1].y(), 0);
  EXPECT_NEAR(t.s.bodies.v[0].y(), -t.s.bodies.v[1].y(), 1e-12);
  EXPECT_LT(t.s.bodies.w[0].norm() + t.s.bodies.w[1].norm(), 1e-9);
  EXPECT_LT(std::abs(t.s.bodies.v[0].x()) + std::abs(t.s.bodies.v[0].z()), 1e-12);
}

// Crossed rods touching at their middles: they push apart along the line of
// centres; the symmetric contact gives no torque.
TEST(HardCases, CrossedRodsPushApartWithoutTorque) {
  TwoRods t(Vec3(0.05, 0, 0), along(Vec3::UnitX()), Vec3(0.05, 0, 0), along(Vec3::UnitY()));
  t.s.bodies.x[1].z() = 2 * t.r * 0.97;
  update_sphere_positions(t.s);
  run_pair(t.s, t.r, 3000);
  EXPECT_GT(t.s.bodies.v[1].z(), 0);
  EXPECT_NEAR(t.s.bodies.v[0].z(), -t.s.bodies.v[1].z(), 1e-12);
  EXPECT_LT(t.s.bodies.w[0].norm() + t.s.bodies.w[1].norm(), 1e-9);
}

// A rod hitting another end on: the axial impact stays on the axis.
TEST(HardCases, RodOnEndStaysOnItsAxis) {
  TwoRods t(Vec3(0.05, 0, 0), along(Vec3::UnitZ()), Vec3(0.05, 0, 0), along(Vec3::UnitZ()));
  t.s.bodies.x[1].z() = 10 * t.r - 0.02 * t.r;  // end spheres overlap by 2 %
  t.s.bodies.v[1] = Vec3(0, 0, -0.5);
  t.s.bodies.v[0] = Vec3(0, 0, 0.5);
  update_sphere_positions(t.s);
  const Scalar worst = run_pair(t.s, t.r, 4000);
  EXPECT_LT(worst, 0.25);
  EXPECT_GT(t.s.bodies.v[1].z(), 0);  // bounced
  EXPECT_LT(std::abs(t.s.bodies.v[1].x()) + std::abs(t.s.bodies.v[1].y()), 1e-12);
}

// Two touching rods straddling the periodic boundary in x move exactly as
// the same pair in the middle of the box, shifted.
TEST(HardCases, RodsAcrossThePeriodicBoundaryMatchTheInterior) {
  const Vec3 gap(0, 2 * 0.98, 0);
  auto make = [&](Scalar x0) {
    TwoRods t(Vec3(x0, 0, 0), along(Vec3::UnitX()), Vec3(x0, 0, 0), along(Vec3::UnitX()));
    t.s.bodies.x[1] += gap * t.r;
    t.s.bodies.v[0] = Vec3(0.2, -0.1, 0.05);  // sliding along, pressing in: friction and spin
    t.s.bodies.w[1] = Vec3(0, 0, 5);
    update_sphere_positions(t.s);
    return t;
  };
  TwoRods inner = make(0.05), edge = make(0.0);  // the second straddles x = 0
  run_pair(inner.s, inner.r, 3000);
  run_pair(edge.s, edge.r, 3000);
  for (int b = 0; b < 2; ++b) {
    const Vec3 d = minimum_image(inner.s.bodies.x[b] - edge.s.bodies.x[b] - Vec3(0.05, 0, 0), inner.s.domain);
    EXPECT_LT(d.norm(), 1e-12) << b;
    EXPECT_LT((inner.s.bodies.v[b] - edge.s.bodies.v[b]).norm(), 1e-9) << b;
    EXPECT_NEAR(inner.s.bodies.q[b].norm(), 1, 1e-14);
  }
}

namespace {
// Runs an elastic sphere gas (no damping or friction: its energy is only
// exchanged) at step dt with only the energy guard able to stop it.
std::string elastic_gas_message(Scalar dt, Scalar duration, Scalar velocity_kick = 1) {
  State s = lsc::test::random_gas(200, 1, 1e-3, 8e-3, 0.5, 1);
  s.material.damping = 0;
  s.material.friction = 0;
  Guards g;
  g.interval = 10;
  g.max_overlap = 1e9;
  Simulation sim(s, dt, 0.3e-3);
  sim.set_guards(g);
  const auto steps = static_cast<int64_t>(duration / dt);
  try {
    sim.run(steps / 2);
    for (Vec3& v : s.bodies.v) v *= velocity_kick;  // energy from outside the laws
    sim.run(steps / 2);
  } catch (const GuardError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Guards, StopKineticEnergyGainedWithoutASource) {
  // The gas of Simulation.ElasticSphereGasConservesEnergy: conserved to
  // 2e-3 at dt = 2e-7 s (t_c / 375), so no fault there; far above the
  // bound (t_c / 3) the collisions gain energy.
  EXPECT_EQ(elastic_gas_message(2e-7, 8e-3), "");
  const std::string big_step = elastic_gas_message(2.5e-5, 0.2);
  EXPECT_NE(big_step.find("kinetic energy gained without a source"), std::string::npos) << big_step;
  EXPECT_NE(big_step.find("likely cause: the time step"), std::string::npos) << big_step;
  // Velocities doubled half way: the energy guard sees it at its next check.
  const std::string kicked = elastic_gas_message(2e-7, 8e-3, 2);
  EXPECT_NE(kicked.find("J more than the walls"), std::string::npos) << kicked;
  EXPECT_NE(kicked.find("t = 0.004"), std::string::npos) << kicked;
}
