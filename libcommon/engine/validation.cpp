#include "libcommon/engine/validation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "libcommon/base/cli.hpp"

namespace lsc {

namespace {

// Refuses what the engine cannot integrate: an impact whose elastic
// overlap (of the material's law) exceeds the engine's limit kMaxOverlapFraction of the radius (the
// law does not hold there; faster still, the spheres pass through each
// other), a step above the damped contact's bound at the impact's own
// largest overlap (a free impact goes no deeper), and a collision that
// needs more than kMaxSteps steps. Returns the step limit of the run.
int64_t check_collision(const CollisionSetup& c, Scalar dt, Scalar gap) {
  constexpr int64_t kMaxSteps = 20000000;
  const Scalar R = c.radius, Rw = c.other_radius();
  const Material& other = c.wall ? *c.wall : c.material;
  const Scalar mass = sphere_mass(c.material.density, R);
  const Scalar m_star = c.wall ? mass : mass / 2, r_star = R * Rw / (R + Rw);
  const Scalar vn = c.speed * std::cos(c.angle_deg * kPi / 180);
  const Scalar xi_impact = impact_overlap(c.material, other, m_star, r_star, vn);
  if (xi_impact > kMaxOverlapFraction * std::min(R, Rw))
    throw UsageError(
        fmt::format("--speed {:.4g} m/s: the {} overlap would reach {:.3g} R (limit {:g} R, of the smaller "
                    "radius); the contact law does not hold there",
                    c.speed, law_name(c.material.law), xi_impact / std::min(R, Rw), kMaxOverlapFraction));
  const StepBound b = step_bound(c.material, other, m_star, r_star, xi_impact);
  if (dt > b.dt)
    throw UsageError(fmt::format("{} {:.4g} s exceeds the stability bound {:.4g} s of this impact ({}); {}",
                                 c.dt > 0 ? "--dt" : "the default step", dt, b.dt,
                                 b.damping_limited ? "the damping rate, 1/gamma" : "1/omega",
                                 c.dt > 0 ? "lower --dt" : "the default rule ignores damping: give --dt"));
  const Scalar tc = contact_time(c.material, other, m_star, r_star, vn);
  const Scalar steps = (tc + 2 * gap / vn) / dt;
  if (steps > kMaxSteps)
    throw UsageError(fmt::format("the collision would take {:.3g} steps (limit {:.3g}); raise --dt", steps,
                                 double(kMaxSteps)));
  return std::max<int64_t>(1000, int64_t(4 * steps));
}

}  // namespace

CollisionResult simulate_collision(const CollisionSetup& c) {
  State s;
  s.material = c.material;
  if (!c.friction) s.material.friction = 0;
  const Scalar R = c.radius, Rw = c.other_radius();
  if (c.wall) {
    if (!(Rw > 0)) throw UsageError("collision on a wall: the wall sphere's radius must be positive");
    if (!(c.dt > 0)) throw UsageError("collision on a wall: give the step (the default rule is a pair's)");
    Material w = *c.wall;
    if (!c.friction) w.friction = 0;
    s.wall_material = walls_if_different(s.material, w);
  }
  s.domain.lo = Vec3::Constant(-20 * std::max(R, Rw));
  s.domain.hi = Vec3::Constant(20 * std::max(R, Rw));
  s.domain.periodic = {false, false, false};
  // Sphere 0 at -x moving +x, sphere 1 at +x (moving -x, or a fixed wall
  // sphere); the impact parameter sets the angle between the relative
  // velocity and the line of centres.
  const Scalar a = c.angle_deg * kPi / 180;
  const Vec3 vrel = c.speed * Vec3(std::cos(a), std::sin(a), 0);
  const Scalar gap = 1e-3 * R;
  add_body(s, Vec3(-R - gap, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
  if (c.wall) {
    add_wall_sphere(s, Vec3(Rw + gap, 0, 0), Rw, Vec3::Zero());
    s.bodies.v[0] = vrel;
  } else {
    add_body(s, Vec3(R + gap, 0, 0), Quat::Identity(), {Vec3::Zero()}, {R}, s.material.density);
    s.bodies.v[0] = 0.5 * vrel;
    s.bodies.v[1] = -0.5 * vrel;
  }
  const Scalar dt = c.dt > 0 ? c.dt : default_time_step(R, s.material);
  const int64_t limit = check_collision(c, dt, gap);
  s.gravity = Vec3::Zero();
  Simulation sim(s, dt, 0.5 * R);
  sim.set_predicted_velocities(c.predicted_velocities);
  sim.set_mixed_precision(c.mixed_precision);

  CollisionResult out{};
  out.dt = dt;
  // Contact = geometric overlap xi > 0; the start and end times are
  // interpolated linearly between steps for sub-step accuracy.
  bool touched = false;
  Scalar xi_prev = R + Rw - (s.bodies.x[1] - s.bodies.x[0]).norm();
  Scalar t_in = 0, t_out = 0;
  for (int64_t k = 0; k < limit; ++k) {
    sim.run(1);
    const Scalar xi = R + Rw - (s.bodies.x[1] - s.bodies.x[0]).norm();
    if (xi > 0) {
      if (!touched) t_in = s.time - dt * xi / (xi - xi_prev);
      touched = true;
      ++out.steps;
      out.max_overlap = std::fmax(out.max_overlap, xi);
    } else if (touched) {
      t_out = s.time - dt * xi / (xi - xi_prev);
      break;
    }
    xi_prev = xi;
  }
  if (!touched) throw Error("collision: the spheres never touched");
  out.contact_time = t_out - t_in;
  // Normal along the line of centres at the end (unchanged for a head-on impact).
  const Vec3 n = (s.bodies.x[0] - s.bodies.x[1]).normalized();
  const Vec3 v = s.bodies.v[0] - s.bodies.v[1];
  const Vec3 n0(-1, 0, 0);
  out.restitution = -v.dot(n) / vrel.dot(n0);
  // Tangential velocity of the contact point, before and after.
  const Vec3 vc = v - (R * s.bodies.w[0] + Rw * s.bodies.w[1]).cross(n);
  const Vec3 vt_after = vc - vc.dot(n) * n;
  const Vec3 vt_before = vrel - vrel.dot(n0) * n0;
  out.tangential_ratio = vt_before.norm() > 0 ? vt_after.dot(vt_before) / vt_before.squaredNorm() : 0;
  out.spin = s.bodies.w[0].norm();
  return out;
}

}  // namespace lsc
