// Canonical validation cases run through the real engine (lsc-validate).
#pragma once
#include "libcommon/engine/simulation.hpp"

namespace lsc {

struct CollisionSetup {
  Scalar radius = 2.5e-3;  // both spheres [m]
  Material material;       // friction ignored unless `friction` is set
  Scalar speed = 2.0;      // relative impact speed [m/s]
  Scalar angle_deg = 0;    // impact angle from the line of centres (oblique impact)
  bool friction = false;
  Scalar dt = 0;                     // 0: the engine's default time step
  bool predicted_velocities = true;  // Simulation::set_predicted_velocities
  bool mixed_precision = false;      // Simulation::set_mixed_precision
};

struct CollisionResult {
  Scalar restitution;       // -v_n(after) / v_n(before)
  Scalar tangential_ratio;  // v_t(after) / v_t(before) at the contact point (oblique)
  Scalar spin;              // |omega| of sphere 1 after the impact [1/s]
  Scalar contact_time;      // [s]
  Scalar max_overlap;       // [m]
  Scalar dt;                // [s]
  int64_t steps;            // steps in contact
};

// Two identical free spheres hitting with relative speed `speed`.
CollisionResult simulate_collision(const CollisionSetup& c);

}  // namespace lsc
