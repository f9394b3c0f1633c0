#include "libcommon/material.hpp"

#include <cmath>

namespace lsc {

Scalar hertz_contact_time(Scalar m_star, Scalar r_star, Scalar e_star, Scalar v) {
  // Elastic Hertz impact: t_c = 2 * I * (m*^2 / (k^2 v))^(1/5) with
  // k = 4/3 E* sqrt(R*) and I = ∫_0^1 dx / sqrt(1 - x^(5/2)) = 1.4716376...
  // (Landau & Lifshitz, Theory of Elasticity §9), i.e. the usual
  // t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
  const Scalar k = 4.0 / 3.0 * e_star * std::sqrt(r_star);
  const Scalar integral = 1.4716375921623523;  // (2/5) B(2/5, 1/2)
  // Maximum overlap xi_max = (5 m* v^2 / (4 k))^(2/5); t_c = 2 I xi_max / v.
  const Scalar xi_max = std::pow(5 * m_star * v * v / (4 * k), 0.4);
  return 2 * integral * xi_max / v;
}

Scalar rayleigh_time(Scalar radius, const Material& m) {
  const Scalar g = m.youngs / (2 * (1 + m.poisson));
  return kPi * radius * std::sqrt(m.density / g) / (0.1631 * m.poisson + 0.8766);
}

Scalar default_time_step(Scalar min_radius, const Material& m, TimeStepRule rule) {
  const Scalar mass = m.density * 4.0 / 3.0 * kPi * std::pow(min_radius, 3);
  const PairMaterial pm = mix(m, m);
  const Scalar tc = hertz_contact_time(mass / 2, min_radius / 2, pm.e_star, rule.reference_speed);
  return tc / rule.steps_per_contact;
}

}  // namespace lsc
