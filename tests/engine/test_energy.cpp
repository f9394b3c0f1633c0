// The energy balance of a dense sheared bed, and invariants of long runs.
//
// Every term of the balance is computed here from the state and the contact
// forces the engine reports, with the contact law written out again (SPEC §2),
// not from the engine's own energy functions:
//   W_walls + W_gravity = dE_kin + dU_Hertz + D_damping + D_sliding
// (U_Hertz: the linear law's spring energy for that law),
// where D_sliding is what the Mindlin springs lost to slip: the work they did
// on the bodies minus the change of their stored energy |s|^2 / (2 k_t). The
// balance closes only if the forces and torques reach the bodies as the
// contacts report them (lever arms, walls, periodic images) and the
// integrator turns them into kinetic energy consistently.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "libcommon/engine/simulation.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/stages.hpp"
#include "scenes.hpp"

using namespace lsc;

namespace {

// The instantaneous energies and dissipation rates of a state.
struct Snapshot {
  double kinetic = 0, potential = 0;  // [J]
  double hertz = 0, spring = 0;       // stored in the contacts [J]
  double wall_power = 0;              // work rate of the walls on the bed [W]
  double damping_rate = 0;            // normal + tangential damping [W], >= 0
  double spring_power = 0;            // work rate of the springs (and sliding forces) [W]
  double worst_coulomb = 0;           // max |F_t| / (mu F_n) over the contacts
  int contacts = 0;
};

Vec3 sphere_velocity(const State& s, int32_t i) {
  const int32_t b = s.spheres.body[i];
  return s.bodies.v[b] + s.bodies.w[b].cross(s.bodies.q[b] * s.spheres.offset[i]);
}

// The constants of a contact of a particle (material p) with a sphere of
// material q: E* and G* of the two (SPEC §2, paper Eqs. 3 and 5); the
// friction and the linear spring are q's (the walls' for a wall contact).
struct PairConstants {
  double e_star, g_star, friction, stiffness;
};
PairConstants pair_constants(const Material& p, const Material& q) {
  const double gp = p.youngs / (2 * (1 + p.poisson)), gq = q.youngs / (2 * (1 + q.poisson));
  return {1 / ((1 - p.poisson * p.poisson) / p.youngs + (1 - q.poisson * q.poisson) / q.youngs),
          1 / ((2 - p.poisson) / gp + (2 - q.poisson) / gq), q.friction, q.stiffness};
}

Snapshot snapshot(Simulation& sim) {
  State& s = sim.state();
  const Material& m = s.material;
  const PairConstants particles = pair_constants(m, m), walls = pair_constants(m, s.walls());
  Snapshot out;
  for (std::size_t k = 0; k < s.num_bodies(); ++k) {
    if (s.bodies.kinematic[k]) {
      for (int32_t i = s.bodies.first[k]; i < s.bodies.first[k] + s.bodies.count[k]; ++i)
        out.wall_power -= s.bodies.v[k].dot(sim.sphere_forces()[i]);  // the bed pushes back on the wall
      continue;
    }
    const Vec3 wb = s.bodies.q[k].conjugate() * s.bodies.w[k];
    out.kinetic += 0.5 * s.bodies.mass[k] * s.bodies.v[k].squaredNorm() +
                   0.5 * wb.dot(s.bodies.inertia[k].cwiseProduct(wb));
    out.potential -= s.bodies.mass[k] * s.gravity.dot(s.bodies.x[k]);
  }
  sim.store_history();
  std::map<std::pair<int32_t, int32_t>, Vec3> springs;
  for (std::size_t c = 0; c < s.history.i.size(); ++c)
    springs[{s.history.i[c], s.history.j[c]}] = s.history.spring[c];
  for (const Contact& c : sim.contacts()) {
    const double ri = s.spheres.r[c.si], rj = s.spheres.r[c.sj];
    const Vec3 d = s.spheres.x[c.si] - s.spheres.x[c.sj] - c.shift;
    const double xi = ri + rj - d.norm(), r_star = ri * rj / (ri + rj);
    const Vec3 n = d.normalized();
    const double li = ri - 0.5 * xi, lj = rj - 0.5 * xi;
    const Vec3 v = sphere_velocity(s, c.si) - sphere_velocity(s, c.sj) -
                   (li * s.bodies.w[c.bi] + lj * s.bodies.w[c.bj]).cross(n);
    const double vn = v.dot(n);
    const Vec3 vt = v - vn * n;
    const bool wall = s.bodies.kinematic[c.bi] || s.bodies.kinematic[c.bj];
    const auto [e_star, g_star, friction, stiffness] = wall ? walls : particles;
    // The elastic normal force and stored energies of the law: Hertz (SPEC
    // §2), or the linear spring k_n xi with k_t = 2/7 k_n (contact_law.hpp).
    const bool linear = m.law == ContactLaw::linear;
    const double k = 4.0 / 3.0 * e_star * std::sqrt(r_star);
    const double fn = c.force.dot(n), f_hertz = linear ? stiffness * xi : k * std::pow(xi, 1.5);
    const double k_t = linear ? 2.0 / 7.0 * stiffness : 8 * g_star * std::sqrt(r_star * xi);
    const Vec3 ft = c.force - fn * n;
    const auto it = springs.find({c.si, c.sj});
    const Vec3 spring = it == springs.end() ? Vec3::Zero() : it->second;
    // A sliding contact (|F_t| at the Coulomb cap) dissipates by sliding
    // with its whole tangential force; a sticking one by its tangential
    // damping F_t - spring. (Split otherwise, a damping force above the cap
    // would count as damping what the cap removes again.)
    const bool sliding = friction > 0 && ft.norm() >= (1 - 1e-9) * friction * fn;
    const Vec3 f_slip = sliding ? ft : spring;
    out.hertz += linear ? 0.5 * stiffness * xi * xi : 0.4 * k * std::pow(xi, 2.5);
    out.spring += spring.squaredNorm() / (2 * k_t);  // Hertz-Mindlin: k_t = 8 G* sqrt(R* xi)
    out.damping_rate += -(fn - f_hertz) * vn - (ft - f_slip).dot(vt);
    out.spring_power += f_slip.dot(vt);
    if (friction > 0) out.worst_coulomb = std::max(out.worst_coulomb, ft.norm() / (friction * fn));
    ++out.contacts;
  }
  return out;
}

// `walls`: "key=value" settings of [wall_material] ("": the particles' material).
SceneConfig bed_config(int aspect_ratio, double mu, ContactLaw law, const std::vector<std::string>& walls) {
  SceneConfig c = parse_config(R"([cell]
size = [4, 9, 8]
[particles]
count = 80
[material]
youngs = 1e6
[fill]
kinetic_tolerance = 1e-3
min_time = 0.1
)",
                               "test");
  c.aspect_ratio = aspect_ratio;
  c.material.friction = mu;
  // The linear law: a spring of about the Hertz contact's stiffness here.
  c.material.law = law;
  c.material.stiffness = 600;
  c.material.restitution = 0.4;
  // Twice the default rule's steps per contact: the accounting here is a
  // trapezoidal quadrature of the rates (error second order in dt), which at
  // the default step leaves ~7e-4 of the work at mu = 0.01 (measured over
  // seeds), too near the limit to tell the engine's error from the test's.
  c.step_rule.steps_per_contact = 40;
  for (const std::string& w : walls)
    set_value(c, "wall_material." + w.substr(0, w.find('=')), w.substr(w.find('=') + 1));
  return c;
}

struct Balance {
  double w_walls = 0, w_gravity = 0, d_kinetic = 0, d_hertz = 0, d_spring = 0, d_damping = 0, d_sliding = 0;
  double worst_coulomb = 0, least_damping_rate = 0;
  double residual() const {
    return w_walls + w_gravity - (d_kinetic + d_hertz + d_spring + d_damping + d_sliding);
  }
};

// Fills the bed, shears it for a while, then accounts for `steps` steps
// (trapezoidal rule for the rates, one evaluation per step).
Balance sheared_balance(int aspect_ratio, double mu, ContactLaw law, const std::vector<std::string>& walls,
                        int steps) {
  const SceneConfig c = bed_config(aspect_ratio, mu, law, walls);
  State s = fill_cell(c, generate_diameters(c), false).state;
  set_wall_velocities(s, c.shear_speed);
  const double dt = scene_time_step(c, s);
  Simulation sim(s, dt, scene_skin(c, s));
  sim.run(2000);  // the walls have set the bed moving
  const Snapshot first = snapshot(sim);
  Snapshot prev = first;
  Balance b;
  double spring_work = 0;
  for (int n = 0; n < steps; ++n) {
    sim.run(1);
    const Snapshot now = snapshot(sim);
    b.w_walls += 0.5 * dt * (prev.wall_power + now.wall_power);
    b.d_damping += 0.5 * dt * (prev.damping_rate + now.damping_rate);
    spring_work += 0.5 * dt * (prev.spring_power + now.spring_power);
    b.worst_coulomb = std::max(b.worst_coulomb, now.worst_coulomb);
    b.least_damping_rate = std::min(b.least_damping_rate, now.damping_rate);
    prev = now;
  }
  b.w_gravity = first.potential - prev.potential;
  b.d_kinetic = prev.kinetic - first.kinetic;
  b.d_hertz = prev.hertz - first.hertz;
  b.d_spring = prev.spring - first.spring;
  b.d_sliding = -spring_work - b.d_spring;
  return b;
}

void expect_balance_closes(int aspect_ratio, double mu, ContactLaw law = ContactLaw::hertz_mindlin,
                           const std::vector<std::string>& walls = {}) {
  const Balance b = sheared_balance(aspect_ratio, mu, law, walls, 10000);
  const double work = std::abs(b.w_walls) + std::abs(b.w_gravity);
  testing::Test::RecordProperty("residual_over_work", std::to_string(b.residual() / work));
  EXPECT_GT(b.w_walls, 0) << "walls " << b.w_walls << " gravity " << b.w_gravity << " kinetic " << b.d_kinetic
                          << " hertz " << b.d_hertz << " spring " << b.d_spring << " damping " << b.d_damping
                          << " sliding " << b.d_sliding;
  EXPECT_LT(std::abs(b.residual()), 1e-3 * work)
      << "walls " << b.w_walls << " gravity " << b.w_gravity << " kinetic " << b.d_kinetic << " hertz "
      << b.d_hertz << " spring " << b.d_spring << " damping " << b.d_damping << " sliding " << b.d_sliding;
  EXPECT_GE(b.d_damping, 0);
  EXPECT_GE(b.least_damping_rate, 0);  // damping never feeds energy in
  EXPECT_GT(b.d_sliding, -1e-3 * work) << "spring " << b.d_spring;
  EXPECT_LE(b.worst_coulomb, 1 + 1e-12);  // |F_t| <= mu F_n in every contact, every step
}

}  // namespace

TEST(EnergyBalance, ShearedSphereBedAtLowFriction) { expect_balance_closes(1, 0.01); }
TEST(EnergyBalance, ShearedSphereBedAtHighFriction) { expect_balance_closes(1, 0.8); }
TEST(EnergyBalance, ShearedRodBedAtHighFriction) { expect_balance_closes(3, 0.8); }
TEST(EnergyBalance, LinearLawSphereBedAtLowFriction) { expect_balance_closes(1, 0.01, ContactLaw::linear); }
TEST(EnergyBalance, LinearLawRodBedAtHighFriction) { expect_balance_closes(3, 0.8, ContactLaw::linear); }
// Walls of another material: stiffer, rougher and less damped than the particles.
TEST(EnergyBalance, ShearedSphereBedOnWallsOfAnotherMaterial) {
  expect_balance_closes(1, 0.1, ContactLaw::hertz_mindlin,
                        {"youngs=3e6", "poisson=0.25", "friction=0.8", "damping=2e-5"});
}
TEST(EnergyBalance, LinearLawRodBedOnWallsOfAnotherMaterial) {
  expect_balance_closes(3, 0.2, ContactLaw::linear, {"stiffness=1500.0", "restitution=0.8", "friction=0.6"});
}

namespace {
double max_quaternion_error(const State& s) {
  double worst = 0;
  for (const Quat& q : s.bodies.q) worst = std::max(worst, std::abs(q.norm() - 1));
  return worst;
}
}  // namespace

TEST(LongRun, FreeRodWrapsExactlyAndKeepsItsAngularMomentum) {
  // A lone rod of three spheres crossing a periodic box of 8 mm every 8
  // steps (12500 crossings) while tumbling: no contact, so every change is
  // the integrator's and the wrapping's own.
  State s;
  s.domain.hi = Vec3::Constant(8e-3);
  s.domain.periodic = {true, true, true};
  s.gravity.setZero();
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  rod_shape(1e-3, 3, off, rad);
  const Vec3 x0(1e-3, 2e-3, 3e-3), v(10, -3, 1.5);
  add_body(s, x0, Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())), off, rad, 850);
  s.bodies.v[0] = v;
  s.bodies.w[0] = Vec3(200, -50, 700);
  const auto angular_momentum = [&] {
    const Quat& q = s.bodies.q[0];
    return Vec3(q * s.bodies.inertia[0].cwiseProduct(q.conjugate() * s.bodies.w[0]));
  };
  const Vec3 l0 = angular_momentum();
  const double dt = 1e-4;
  const int steps = 100000;
  Simulation sim(s, dt, 0.1e-3);
  sim.run(steps);
  const double eps = std::numeric_limits<double>::epsilon(), side = 8e-3;
  for (int a = 0; a < 3; ++a) {
    // Exact position: x0 + v t, wrapped into [0, side).
    const double exact = x0[a] + v[a] * dt * steps;
    const double wrapped = exact - std::floor(exact / side) * side;
    EXPECT_NEAR(s.bodies.x[0][a], wrapped, 4 * steps * eps * side) << "axis " << a;
    EXPECT_GE(s.bodies.x[0][a], 0);
    EXPECT_LT(s.bodies.x[0][a], side);
  }
  EXPECT_LT(max_quaternion_error(s), 1e-14);
  // DLM conserves it when torque free; the frame changes of each step round.
  EXPECT_LT((angular_momentum() - l0).norm(), 16 * steps * eps * l0.norm());
}

TEST(LongRun, ContactForcesCancelAndMomentumIsConserved) {
  // A damped frictional rod gas in a periodic box: the contact forces on all
  // bodies sum to zero (Newton's third law) at every check, so the total
  // momentum stays where it was; orientations stay unit quaternions.
  State s = lsc::test::random_gas(80, 3, 1e-3, 8e-3, 0.5, 7);
  s.material.friction = 0.5;
  const auto momentum = [&] {
    Vec3 p = Vec3::Zero();
    double scale = 0;
    for (std::size_t k = 0; k < s.num_bodies(); ++k) {
      p += s.bodies.mass[k] * s.bodies.v[k];
      scale += s.bodies.mass[k] * s.bodies.v[k].norm();
    }
    return std::pair{p, scale};
  };
  const auto [p0, scale] = momentum();
  Simulation sim(s, 1e-7, 0.1e-3);
  double worst_force = 0, worst_q = 0;
  int contact_checks = 0;
  for (int n = 0; n < 200; ++n) {
    sim.run(100);
    Vec3 sum = Vec3::Zero();
    double total = 0;
    for (const Vec3& f : sim.sphere_forces()) {
      sum += f;
      total += f.norm();
    }
    if (total > 0) {
      worst_force = std::max(worst_force, sum.norm() / total);
      ++contact_checks;
    }
    worst_q = std::max(worst_q, max_quaternion_error(s));
  }
  EXPECT_GT(contact_checks, 50);
  EXPECT_LT(worst_force, 1e-14);
  EXPECT_LT((momentum().first - p0).norm(), 1e-12 * scale);
  EXPECT_LT(worst_q, 1e-14);
}
