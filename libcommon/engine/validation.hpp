// Canonical validation cases run through the real engine (lsc-validate).
#pragma once
#include <optional>

#include "libcommon/engine/simulation.hpp"

namespace lsc {

struct CollisionSetup {
  Scalar radius = 2.5e-3;  // both spheres, or the particle on a wall [m]
  Material material;       // friction ignored unless `friction` is set
  Scalar speed = 2.0;      // relative impact speed [m/s]
  Scalar angle_deg = 0;    // impact angle from the line of centres (oblique impact)
  bool friction = false;
  Scalar dt = 0;                     // 0: the engine's default time step (not on a wall)
  bool predicted_velocities = true;  // Simulation::set_predicted_velocities
  bool mixed_precision = false;      // Simulation::set_mixed_precision
  // A particle on a wall: sphere 1 is then a fixed wall sphere (kinematic,
  // as the cell's walls) of this material and radius, which sphere 0 hits
  // at `speed` (reduced mass: sphere 0's; the pair's constants: mix(material, wall)).
  std::optional<Material> wall;
  Scalar wall_radius = 0;  // [m], with `wall`
  // The radius of what sphere 0 hits: the wall sphere or its twin [m].
  Scalar other_radius() const { return wall ? wall_radius : radius; }
};

struct CollisionResult {
  Scalar restitution;       // -v_n(after) / v_n(before)
  Scalar tangential_ratio;  // v_t(after) / v_t(before) at the contact point (oblique)
  Scalar spin;              // |omega| of sphere 0 after the impact [1/s]
  Scalar contact_time;      // [s]
  Scalar max_overlap;       // [m]
  Scalar dt;                // [s]
  int64_t steps;            // steps in contact
};

// Two identical free spheres hitting with relative speed `speed`, or one
// on a wall sphere (CollisionSetup::wall).
CollisionResult simulate_collision(const CollisionSetup& c);

}  // namespace lsc
