// Material mixing and time scales of the Hertz contact (SPEC §2), the
// time scales of a material's law, and the one name of each material
// parameter. One function mixes every pair, particle-particle and
// particle-wall alike.
#pragma once
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "libcommon/engine/state.hpp"

namespace lsc {

// A parameter of a Material by the one name it has everywhere: the scene's
// [material] and [wall_material] keys, the HDF5 attributes of
// /state/material and /state/wall_material, the JSON and the Python module.
// (The law itself is the key "law".)
struct MaterialKey {
  const char* name;
  const char* unit;  // as HDF5 writes it (`<name>_units`)
  Scalar Material::*member;
  std::optional<ContactLaw> law;  // a parameter of this law only
  bool wall;                      // the walls may differ in it (not the density: walls are kinematic)
  const char* legacy;             // its attribute in files of schema version 1
};
const std::vector<MaterialKey>& material_keys();
const MaterialKey& material_key(const std::string& name);  // Error for a name not in the table
// Whether a walls' material `w` differs from the particles' `p` in any key
// of p's law that the walls may set.
bool walls_differ(const Material& p, const Material& w);
// w where the walls differ from the particles' p, else none
// (State::wall_material: walls() is then p).
std::optional<Material> walls_if_different(const Material& p, const Material& w);

// Effective constants of a pair of materials.
struct PairMaterial {
  Scalar e_star;  // E* = ((1-nu_i^2)/E_i + (1-nu_j^2)/E_j)^-1
  Scalar g_star;  // G* = ((2-nu_i)/G_i + (2-nu_j)/G_j)^-1, G = E/(2(1+nu))
  Scalar a_n;     // normal dissipative constant A_n [s]
  Scalar a_t;     // tangential dissipative constant A_t = 2 A_n E* (Parteli & Poeschel 2016)
  Scalar mu;      // Coulomb friction coefficient
};

// A sphere of material a against one of material b: E* (paper Eq. (3)),
// G* (Eq. (5); Eq. (6) for identical materials) from both; A_n and mu are
// properties of the contact and b's: a particle on a wall takes the walls'
// (State::wall_material). A_t from them. Not symmetric: the particle first.
inline PairMaterial mix(const Material& a, const Material& b) {
  const Scalar ga = a.youngs / (2 * (1 + a.poisson));
  const Scalar gb = b.youngs / (2 * (1 + b.poisson));
  PairMaterial m;
  m.e_star = 1 / ((1 - a.poisson * a.poisson) / a.youngs + (1 - b.poisson * b.poisson) / b.youngs);
  m.g_star = 1 / ((2 - a.poisson) / ga + (2 - b.poisson) / gb);
  m.a_n = b.damping;
  m.a_t = 2 * m.a_n * m.e_star;
  m.mu = b.friction;
  return m;
}

// The Hertz stiffness k = 4/3 E* sqrt(R*) (paper Eq. (2)), from sqrt(R*):
// the one definition, used by the force, the step bound and the contact time.
// (T: the real type of the pair kernel, Simulation::set_mixed_precision.)
template <class T>
inline T hertz_stiffness(T e_star, T sqrt_r_star) {
  return T(4.0 / 3.0) * e_star * sqrt_r_star;
}

// Duration of an elastic Hertz impact of reduced mass m* and radius R* at
// normal speed v: t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5) (Hertz 1882).
Scalar hertz_contact_time(Scalar m_star, Scalar r_star, Scalar e_star, Scalar v);

// Default time step: the Hertz contact time of two of the smallest spheres
// colliding head-on at the reference speed, divided by steps_per_contact.
// Of the material's law (contact_time below).
struct TimeStepRule {
  Scalar reference_speed = 1.0;  // [m/s]
  Scalar steps_per_contact = 20.0;
};
Scalar default_time_step(Scalar min_radius, const Material& m, TimeStepRule rule = {});

// The largest overlap the engine can accept at all, as a fraction of the
// smaller radius of a pair: half a radius is a broken state, not a contact.
// lsc-validate refuses impacts that would reach it. A scene accepts less
// (run.max_overlap, SceneConfig): its guards stop beyond that and its
// time-step bound holds up to it.
inline constexpr Scalar kMaxOverlapFraction = 0.5;

// Stability bound of the time step for one pair of the damped Hertz law
// (SPEC §2, Brilliantov et al. 1996) at overlap xi. Linearised there, the
// contact has stiffness K = dF/dxi = 3/2 k sqrt(xi) (k = 4/3 E* sqrt(R*)) and
// damping constant dF/dxi' = A_n K, so omega^2 = K / m* and the damping rate
// gamma = A_n omega^2. Velocity Verlet is stable for omega dt < 2 and its
// explicit damping for gamma dt < 2; the bound keeps half of each:
// dt <= min(1 / omega, 1 / gamma). (For an elastic impact, 1/omega at its
// largest overlap is t_c / 4.03.)
struct StepBound {
  Scalar dt;             // the bound [s]
  Scalar omega, gamma;   // [1/s]
  bool damping_limited;  // 1/gamma < 1/omega
};
StepBound pair_step_bound(const PairMaterial& m, Scalar m_star, Scalar r_star, Scalar xi);

// The law's name in scenes and files ("hertz_mindlin", "linear"), and back
// (UsageError starting with `where` for another name).
const char* law_name(ContactLaw law);
ContactLaw parse_law(const std::string& name, const std::string& where);

// A pair of two spheres of material m with reduced mass m* and radius R*,
// by the material's law (contact_law.hpp): the largest overlap and the
// duration of an elastic head-on impact at normal speed v, and the step
// bound at overlap xi.
// (contact_time and step_bound of a and b: a sphere of a against one of b, as mix.)
Scalar impact_overlap(const Material& m, Scalar m_star, Scalar r_star, Scalar v);
Scalar impact_overlap(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar v);
Scalar contact_time(const Material& m, Scalar m_star, Scalar r_star, Scalar v);
Scalar contact_time(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar v);
StepBound step_bound(const Material& m, Scalar m_star, Scalar r_star, Scalar xi);
StepBound step_bound(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar xi);

}  // namespace lsc
