// Whole-engine properties: energy conservation of elastic gases, and
// results that do not depend on the neighbour skin or the thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <limits>
#include <map>

#include "libcommon/engine/contact_law.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/simulation.hpp"
#include "scenes.hpp"

using namespace lsc;
using lsc::test::random_gas;

namespace {

double total_energy(const Simulation& sim) {
  return sim.kinetic_energy() + sim.elastic_energy() + sim.potential_energy();
}

void expect_energy_conserved(State s, double dt, int steps, double tol, int min_contacts) {
  s.material.damping = 0;
  s.material.friction = 0;
  s.gravity = Vec3::Zero();
  Simulation sim(s, dt, 0.3e-3);
  ASSERT_FALSE(sim.effects().friction || sim.effects().damping || sim.effects().gravity);
  const double e0 = total_energy(sim);
  int64_t contact_steps = 0;
  double worst = 0;
  for (int n = 0; n < steps / 50; ++n) {
    sim.run(50);
    contact_steps += static_cast<int64_t>(sim.contacts().size());
    worst = std::max(worst, std::abs(total_energy(sim) / e0 - 1));
  }
  EXPECT_LT(worst, tol);
  EXPECT_GT(contact_steps, min_contacts);  // many collisions took place
}

}  // namespace

TEST(Simulation, ElasticSphereGasConservesEnergy) {
  // 200 spheres of ~1 mm, ~10 % solid fraction, speeds ~0.5 m/s.
  State s = random_gas(200, 1, 1e-3, 8e-3, 0.5, 1);
  expect_energy_conserved(s, 2e-7, 40000, 2e-3, 2000);
}

TEST(Simulation, ElasticRodGasConservesEnergy) {
  State s = random_gas(60, 4, 1e-3, 8e-3, 0.5, 2);
  expect_energy_conserved(s, 1e-7, 40000, 2e-3, 1000);
}

namespace {
// Over 512 spheres, so that the loops really run on several threads:
// 700 spheres, or 400 rods of `aspect_ratio` spheres.
State dense_frictional_gas(int aspect_ratio = 1) {
  State s =
      random_gas(aspect_ratio == 1 ? 700 : 400, aspect_ratio, 1e-3, 12e-3, 0.3, 3, {true, false, false});
  s.material.friction = 0.5;
  s.gravity = Vec3(0, 0, -9.81);
  // Floor of wall spheres, moving in x, so contacts last and springs load.
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      add_wall_sphere(s, Vec3((i + 0.5) * 0.5e-3, (j + 0.5) * 0.5e-3, -0.25e-3), 0.25e-3, Vec3(0.01, 0, 0));
  return s;
}

void run_state(State& s, double skin, int steps) {
  Simulation sim(s, 2e-7, skin);
  sim.run(steps);
}
}  // namespace

TEST(Simulation, ResultsDoNotDependOnSkin) {
  State a = dense_frictional_gas(), b = a;
  run_state(a, 0.05e-3, 20000);
  run_state(b, 0.5e-3, 20000);
  double scale = 0;
  for (std::size_t k = 0; k < a.num_bodies(); ++k) {
    const Vec3 d = minimum_image(a.bodies.x[k] - b.bodies.x[k], a.domain);
    EXPECT_LT(d.norm(), 1e-10) << "body " << k;
    scale = std::max(scale, (a.bodies.v[k] - b.bodies.v[k]).norm());
  }
  EXPECT_LT(scale, 1e-7);
}

// Pair forces are summed per sphere in a fixed order and each thread's
// bodies depend on those bodies alone: bitwise identical for any thread count, for
// spheres and for rods, in double and in the mixed-precision kernel.
TEST(Simulation, ResultsDoNotDependOnThreadCount) {
  const int before = omp_get_max_threads();
  for (int ar : {1, 4})
    for (bool mixed : {false, true}) {
      auto run_on = [&](int threads) {
        State s = dense_frictional_gas(ar);
        omp_set_num_threads(threads);
        Simulation sim(s, 2e-7, 0.2e-3);
        sim.set_mixed_precision(mixed);
        sim.run(5000);
        sim.store_history();
        const std::size_t contacts = sim.contacts().size();
        return std::make_pair(s, contacts);
      };
      const auto [a, contacts] = run_on(1);
      // The compared state has contacts with live tangential springs.
      ASSERT_GT(a.num_spheres(), 512u);
      ASSERT_GT(contacts, 10u);
      ASSERT_GT(a.history.i.size(), 10u);
      for (int threads : {2, 3}) {
        const State b = run_on(threads).first;
        for (std::size_t k = 0; k < a.num_bodies(); ++k) {
          EXPECT_EQ(a.bodies.x[k], b.bodies.x[k])
              << "AR " << ar << ", " << threads << " threads, body " << k << (mixed ? ", mixed" : "");
          EXPECT_EQ(a.bodies.w[k], b.bodies.w[k]) << "AR " << ar << ", " << threads << " threads, body " << k;
          EXPECT_EQ(a.bodies.q[k].coeffs(), b.bodies.q[k].coeffs()) << "AR " << ar << ", body " << k;
        }
        ASSERT_EQ(a.history.i, b.history.i);
        ASSERT_EQ(a.history.j, b.history.j);
        for (std::size_t k = 0; k < a.history.i.size(); ++k)
          EXPECT_EQ(a.history.spring[k], b.history.spring[k]);
      }
    }
  omp_set_num_threads(before);
}

// A run's steps between two neighbour builds run in one parallel region: a
// run cut into pieces (one of a single step) gives the bits of one run, with
// rebuilds inside and between the pieces, and a guard that trips inside a
// threaded run stops it with a GuardError at a step that is a multiple of its interval.
TEST(Simulation, RunsInPiecesEqualOneRunAndGuardsStopThreadedRuns) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  for (int ar : {1, 4}) {
    State a = dense_frictional_gas(ar), b = a;
    Simulation one(a, 2e-7, 0.05e-3), pieces(b, 2e-7, 0.05e-3);
    one.run(3000);
    for (int steps : {1, 999, 2000}) pieces.run(steps);
    ASSERT_GT(one.neighbors().builds, 3) << "AR " << ar << ": rebuilds inside the run";
    EXPECT_EQ(a.step, b.step);
    for (std::size_t k = 0; k < a.num_bodies(); ++k) {
      EXPECT_EQ(a.bodies.x[k], b.bodies.x[k]) << "AR " << ar << ", body " << k;
      EXPECT_EQ(a.bodies.w[k], b.bodies.w[k]) << "AR " << ar << ", body " << k;
    }
    Guards g;
    g.interval = 7;
    g.max_speed = 0.5 * a.bodies.v[0].norm() + 1e-9;  // some body is faster than that
    State c = a;
    Simulation guarded(c, 2e-7, 0.05e-3);
    guarded.set_guards(g);
    const int64_t start = c.step;
    EXPECT_THROW(guarded.run(100), GuardError) << "AR " << ar;
    EXPECT_EQ(c.step % 7, 0) << "AR " << ar;  // guards run at steps that are multiples of it
    EXPECT_GT(c.step, start);
  }
  omp_set_num_threads(before);
}

// The pair loop runs the contact law over every listed pair, touching or
// not, and zeroes what a pair not touching gets: two frictional spheres
// after an oblique impact stay in the list (the skin is a radius) but keep
// no spring, and move on at constant velocity and spin.
TEST(Simulation, APairThatSeparatesKeepsNoSpringAndNoForce) {
  State s;
  s.material.friction = 0.3;
  const Scalar R = 2.5e-3;
  s.domain.lo = Vec3(-20 * R, -20 * R, -20 * R);
  s.domain.hi = Vec3(20 * R, 20 * R, 20 * R);
  s.domain.periodic = {false, false, false};
  s.gravity = Vec3::Zero();
  add_body(s, Vec3(-1.001 * R, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
  add_body(s, Vec3(1.001 * R, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
  s.bodies.v[0] = Vec3(0.05, 0.1, 0);
  s.bodies.v[1] = Vec3(-0.05, -0.1, 0);
  const Scalar dt = default_time_step(R, s.material);
  Simulation sim(s, dt, R);
  auto gap = [&] { return (s.bodies.x[1] - s.bodies.x[0]).norm() - 2 * R; };
  bool touched = false;
  for (int k = 0; k < 100000 && !(touched && gap() > 0); ++k) {
    sim.run(1);
    if (gap() < 0 && !touched) {
      touched = true;
      sim.run(2);
      sim.store_history();
      ASSERT_EQ(s.history.i.size(), 1u);  // a live spring while in contact
      EXPECT_GT(s.history.spring[0].norm(), 0);
    }
  }
  ASSERT_TRUE(touched);
  ASSERT_GT(gap(), 0);
  ASSERT_EQ(sim.neighbors().num_pairs(), 1u);  // still listed
  sim.run(10);
  sim.store_history();
  EXPECT_TRUE(s.history.i.empty());
  const Vec3 v0 = s.bodies.v[0], w0 = s.bodies.w[0], v1 = s.bodies.v[1];
  EXPECT_GT(w0.norm(), 0);  // friction spun them up
  sim.run(100);
  ASSERT_LT(gap(), R / 2);  // not yet out of the list
  EXPECT_EQ(s.bodies.v[0], v0);
  EXPECT_EQ(s.bodies.w[0], w0);
  EXPECT_EQ(s.bodies.v[1], v1);
  EXPECT_TRUE(sim.contacts().empty());
}

// The vectorised pair loop against the contact law evaluated pair by pair
// here: a sheared frictional gas's contacts with springs of every kind (as
// loaded, tilted out of the tangent plane, far beyond the Coulomb cap, and
// none), including periodic images and the wall floor. (A spring along the
// normal is left out: its projection is rounding noise, which the law
// rescales to the spring's length, so its direction is not reproducible.)
namespace {
// The contacts of a sheared frictional gas with springs of every kind (as
// loaded, tilted out of the tangent plane, far beyond the Coulomb cap, and
// none), the springs set, and the forces the pair loop gives them (mixed:
// in the mixed-precision kernel).
struct LoadedContacts {
  State s;
  std::map<std::pair<int32_t, int32_t>, Vec3> spring0;
  std::vector<Contact> contacts;
  std::size_t pairs = 0;
};
LoadedContacts loaded_contacts(bool mixed) {
  LoadedContacts out;
  State& s = out.s;
  s = dense_frictional_gas();
  {
    Simulation sim(s, 2e-7, 0.2e-3);
    sim.run(5000);
    sim.store_history();
  }
  for (std::size_t k = 0; k < s.history.i.size(); ++k) {
    const int32_t i = s.history.i[k], j = s.history.j[k];
    Vec3& sp = s.history.spring[k];
    const Vec3 n = minimum_image(s.spheres.x[i] - s.spheres.x[j], s.domain).normalized();
    if (k % 4 == 1) sp += sp.norm() * n;  // tilted out of the tangent plane by 45°
    if (k % 4 == 2) sp *= 1e3;
    if (k % 4 == 3) sp.setZero();
    out.spring0[{i, j}] = sp;
  }
  Simulation sim(s, 2e-7, 0.2e-3);
  sim.set_mixed_precision(mixed);
  sim.run(0);  // the forces of the current state, with the springs above
  out.contacts = sim.contacts();
  out.pairs = sim.neighbors().num_pairs();
  return out;
}
}  // namespace

// The mixed-precision kernel gives each pair the force of the law in
// double to float's rounding: relative 1e-5, plus the rounding of the
// overlap, eps_float (R_i + R_j) / xi, which the Hertz force carries 3/2-fold
// (and the friction cap with it), of the force's terms (the elastic and the
// damping one, which nearly cancel in a contact coming apart). It is not
// the double kernel (some force differs).
TEST(Simulation, TheMixedPrecisionPairLoopIsTheLawToFloatRounding) {
  const LoadedContacts d = loaded_contacts(false), m = loaded_contacts(true);
  ASSERT_EQ(d.contacts.size(), m.contacts.size());
  ASSERT_GT(d.contacts.size(), 32u);
  double worst = 0, differs = 0;
  for (std::size_t k = 0; k < d.contacts.size(); ++k) {
    const Contact &a = d.contacts[k], &b = m.contacts[k];
    ASSERT_EQ(a.si, b.si);
    ASSERT_EQ(a.sj, b.sj);
    const Scalar ri = d.s.spheres.r[a.si], rj = d.s.spheres.r[a.sj];
    const Scalar xi = ri + rj - (d.s.spheres.x[a.si] - d.s.spheres.x[a.sj] - a.shift).norm();
    const Scalar eps = std::numeric_limits<float>::epsilon();
    const Vec3 n = (d.s.spheres.x[a.si] - d.s.spheres.x[a.sj] - a.shift).normalized();
    const Material& mt = d.s.material;
    const Scalar kh =
        4.0 / 3.0 * mt.youngs / (2 * (1 - mt.poisson * mt.poisson)) * std::sqrt(ri * rj / (ri + rj));
    const Scalar vn = (d.s.bodies.v[a.bi] - d.s.bodies.v[a.bj]).dot(n);
    const Scalar terms = kh * std::sqrt(xi) * (xi + 1.5 * mt.damping * std::abs(vn));
    const Scalar tol = (1e-5 + 10 * eps * (ri + rj) / xi) * (a.force.norm() + (1 + mt.friction) * terms);
    const Scalar err = (a.force - b.force).norm();
    EXPECT_LE(err, tol) << "pair " << a.si << "-" << a.sj << ", xi / (R_i + R_j) = " << xi / (ri + rj);
    worst = std::max(worst, err / tol);
    differs = std::max(differs, err / a.force.norm());
  }
  EXPECT_GT(differs, 1e-12);  // the float kernel ran
  RecordProperty("worst_error_over_tolerance", std::to_string(worst));
}

// contacts() reports the forces of the kernel that ran last, also after
// the precision changes between runs of one Simulation.
TEST(Simulation, ContactsFollowThePrecisionOfTheLastRun) {
  State s = dense_frictional_gas();
  Simulation sim(s, 2e-7, 0.2e-3);
  sim.run(2000);
  sim.run(0);
  const std::vector<Contact> d = sim.contacts();
  ASSERT_GT(d.size(), 32u);
  sim.set_mixed_precision(true);
  EXPECT_EQ(sim.contacts().size(), d.size());  // still the double run's
  sim.run(0);
  const std::vector<Contact> m = sim.contacts();
  ASSERT_EQ(m.size(), d.size());
  for (std::size_t k = 0; k < d.size(); ++k)
    EXPECT_LE((m[k].force - d[k].force).norm(), 1e-3 * d[k].force.norm());
  sim.run(500);  // (a rebuild may come in between)
  sim.set_mixed_precision(false);
  sim.store_history();
  State copy = s;
  sim.run(0);
  const std::vector<Contact> back = sim.contacts();
  ASSERT_FALSE(back.empty());
  Simulation fresh(copy, 2e-7, 0.2e-3);  // the same state and springs, in double
  fresh.run(0);
  const std::vector<Contact> want = fresh.contacts();
  ASSERT_EQ(back.size(), want.size());
  // (Not bit for bit: a new Simulation predicts the damping's velocities
  // afresh; an older list's forces would be another pair's.)
  for (std::size_t k = 0; k < back.size(); ++k)
    EXPECT_LE((back[k].force - want[k].force).norm(), 0.05 * want[k].force.norm()) << k;
}

TEST(Simulation, PairLoopMatchesTheContactLawPairByPair) {
  const LoadedContacts loaded = loaded_contacts(false);
  const State& s = loaded.s;
  const auto& spring0 = loaded.spring0;
  const std::vector<Contact>& contacts = loaded.contacts;
  ASSERT_GT(s.history.i.size(), 32u);
  const Scalar dt = 2e-7;  // loaded_contacts' step
  ASSERT_GT(contacts.size(), 32u);
  ASSERT_GT(loaded.pairs, 500u);  // the vector loop's main part runs
  const PairMaterial pm = mix(s.material, s.material);
  const auto& x = s.spheres.x;
  const auto& r = s.spheres.r;
  int sliding = 0, periodic = 0;
  for (const Contact& k : contacts) {
    const int32_t i = k.si, j = k.sj;
    const Vec3 d = x[i] - x[j] - k.shift;
    const Scalar dist = d.norm();
    ContactGeometry c{d / dist, r[i] + r[j] - dist, r[i] * r[j] / (r[i] + r[j]),
                      s.bodies.v[i] - s.bodies.v[j]};
    const Scalar li = r[i] - 0.5 * c.xi, lj = r[j] - 0.5 * c.xi;
    c.v_rel -= (li * s.bodies.w[i] + lj * s.bodies.w[j]).cross(c.n);
    const auto it = spring0.find({i, j});
    Vec3 sp = it == spring0.end() ? Vec3::Zero() : it->second;
    const Vec3 f = contact_force<true, true>(pm, c, dt, sp);
    EXPECT_LE((k.force - f).norm(), 1e-12 * f.norm()) << "pair " << i << "-" << j;
    const Scalar fn = f.dot(c.n), ft = (f - fn * c.n).norm();
    sliding += ft > (1 - 1e-9) * pm.mu * fn;
    periodic += k.shift.squaredNorm() > 0;
  }
  EXPECT_GT(sliding, 5);  // the cap was exercised
  EXPECT_GT(periodic, 0);
}

// The forces the kicks use are each body's contacts summed here: the force,
// and the moment about its centre of mass of each contact force at its
// contact point; and the spheres' forces summed over each body.
TEST(Simulation, RodForcesAndTorquesAreTheSumsOfTheirContacts) {
  State s = dense_frictional_gas(3);  // rods, and a floor of wall spheres
  Simulation sim(s, 2e-7, 0.2e-3);
  sim.run(5000);
  const std::vector<Contact> contacts = sim.contacts();
  ASSERT_GT(contacts.size(), 10u);
  const std::size_t nb = s.num_bodies();
  std::vector<Vec3> f(nb, Vec3::Zero()), t(nb, Vec3::Zero()), fs(nb, Vec3::Zero());
  std::vector<Scalar> scale(nb, 0);
  for (const Contact& c : contacts) {
    f[c.bi] += c.force;
    f[c.bj] -= c.force;
    t[c.bi] += (c.point - s.bodies.x[c.bi]).cross(c.force);
    t[c.bj] -= (c.point - c.shift - s.bodies.x[c.bj]).cross(c.force);
    scale[c.bi] += c.force.norm();
    scale[c.bj] += c.force.norm();
  }
  const std::vector<Vec3> sf = sim.sphere_forces();
  for (std::size_t i = 0; i < sf.size(); ++i) fs[s.spheres.body[i]] += sf[i];
  int touched = 0, tangential = 0;
  for (std::size_t k = 0; k < nb; ++k) {
    const Scalar tol = 1e-12 * scale[k], arm = 2e-3;  // (above the rods' half length)
    EXPECT_LE((sim.body_forces()[k] - f[k]).norm(), tol) << "body " << k;
    EXPECT_LE((fs[k] - f[k]).norm(), tol) << "body " << k;
    EXPECT_LE((sim.body_torques()[k] - t[k]).norm(), tol * arm) << "body " << k;
    touched += scale[k] > 0;
  }
  for (const Contact& c : contacts) {
    const Vec3 n = (s.spheres.x[c.si] - s.spheres.x[c.sj] - c.shift).normalized();
    tangential += (c.force - c.force.dot(n) * n).norm() > 1e-3 * c.force.norm();
  }
  EXPECT_GT(touched, 10);
  EXPECT_GT(tangential, 5);  // friction gives the contact points' moments
}

// with_flags hands each combination of run-time flags to the matching
// compile-time instance, in order.
TEST(Dispatch, EveryCombinationReachesItsInstance) {
  for (int m = 0; m < 8; ++m) {
    const bool a = m & 1, b = m & 2, c = m & 4;
    int got = -1;
    lsc::with_flags(
        [&](auto x, auto y, auto z) {
          got = int(decltype(x)::value) + 2 * decltype(y)::value + 4 * decltype(z)::value;
        },
        a, b, c);
    EXPECT_EQ(got, m);
  }
}
