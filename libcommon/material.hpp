// Material mixing and time scales of the Hertz contact (SPEC §2). One
// function mixes every pair, particle-particle and particle-wall alike.
#pragma once
#include <cmath>

#include "libcommon/state.hpp"

namespace lsc {

// Effective constants of a pair of materials.
struct PairMaterial {
  Scalar e_star;    // E* = ((1-nu_i^2)/E_i + (1-nu_j^2)/E_j)^-1
  Scalar g_star;    // G* = ((2-nu_i)/G_i + (2-nu_j)/G_j)^-1, G = E/(2(1+nu))
  Scalar a_n;       // normal dissipative constant A_n [s]
  Scalar a_t;       // tangential dissipative constant A_t = 2 A_n E* (Parteli & Poeschel 2016)
  Scalar mu;        // Coulomb friction coefficient
};

inline PairMaterial mix(const Material& a, const Material& b) {
  const Scalar ga = a.youngs / (2 * (1 + a.poisson));
  const Scalar gb = b.youngs / (2 * (1 + b.poisson));
  PairMaterial m;
  m.e_star = 1 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs);
  m.g_star = 1 / ((2 - a.poisson) / ga + (2 - b.poisson) / gb);
  m.a_n = 0.5 * (a.damping + b.damping);
  m.a_t = 2 * m.a_n * m.e_star;
  m.mu = std::fmin(a.friction, b.friction);
  return m;
}

// Duration of an elastic Hertz impact of reduced mass m* and radius R* at
// normal speed v: t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5) (Hertz 1882).
Scalar hertz_contact_time(Scalar m_star, Scalar r_star, Scalar e_star, Scalar v);

// Rayleigh time of a sphere: pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
Scalar rayleigh_time(Scalar radius, const Material& m);

// Default time step: the Hertz contact time of two of the smallest spheres
// colliding head-on at the reference speed, divided by steps_per_contact.
struct TimeStepRule {
  Scalar reference_speed = 1.0;      // [m/s]
  Scalar steps_per_contact = 20.0;
};
Scalar default_time_step(Scalar min_radius, const Material& m, TimeStepRule rule = {});

}  // namespace lsc
