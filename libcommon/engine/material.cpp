#include "libcommon/engine/material.hpp"

#include <cmath>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/contact_law.hpp"

namespace lsc {

Scalar hertz_contact_time(Scalar m_star, Scalar r_star, Scalar e_star, Scalar v) {
  // Elastic Hertz impact: t_c = 2 * I * (m*^2 / (k^2 v))^(1/5) with
  // k = 4/3 E* sqrt(R*) and I = ∫_0^1 dx / sqrt(1 - x^(5/2)) = 1.4716376...
  // (Landau & Lifshitz, Theory of Elasticity §9), i.e. the usual
  // t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
  const Scalar k = hertz_stiffness(e_star, std::sqrt(r_star));
  const Scalar integral = 1.4716375921623523;  // (2/5) B(2/5, 1/2)
  // Maximum overlap xi_max = (5 m* v^2 / (4 k))^(2/5); t_c = 2 I xi_max / v.
  const Scalar xi_max = std::pow(5 * m_star * v * v / (4 * k), 0.4);
  return 2 * integral * xi_max / v;
}

StepBound pair_step_bound(const PairMaterial& m, Scalar m_star, Scalar r_star, Scalar xi) {
  const Scalar k = hertz_stiffness(m.e_star, std::sqrt(r_star));
  const Scalar stiffness = 1.5 * k * std::sqrt(xi);  // d/dxi of k xi^(3/2)
  StepBound b;
  b.omega = std::sqrt(stiffness / m_star);
  b.gamma = m.a_n * b.omega * b.omega;  // (3/2) A_n k sqrt(xi) / m*, Brilliantov 1996
  b.damping_limited = b.gamma > b.omega;
  b.dt = 1 / std::fmax(b.omega, b.gamma);
  return b;
}

Scalar default_time_step(Scalar min_radius, const Material& m, TimeStepRule rule) {
  const Scalar mass = sphere_mass(m.density, min_radius);
  return contact_time(m, mass / 2, min_radius / 2, rule.reference_speed) / rule.steps_per_contact;
}

const char* law_name(ContactLaw law) { return law == ContactLaw::linear ? "linear" : "hertz_mindlin"; }

ContactLaw parse_law(const std::string& name, const std::string& where) {
  if (name == "hertz_mindlin") return ContactLaw::hertz_mindlin;
  if (name == "linear") return ContactLaw::linear;
  throw UsageError(where + " = \"" + name + "\": not a contact law (\"hertz_mindlin\" or \"linear\")");
}

Scalar impact_overlap(const Material& m, Scalar m_star, Scalar r_star, Scalar v) {
  return impact_overlap(m, m, m_star, r_star, v);
}
Scalar impact_overlap(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar v) {
  return with_law(a, b, [&](const auto& law) { return law.impact_overlap(m_star, r_star, v); });
}
Scalar contact_time(const Material& m, Scalar m_star, Scalar r_star, Scalar v) {
  return contact_time(m, m, m_star, r_star, v);
}
Scalar contact_time(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar v) {
  return with_law(a, b, [&](const auto& law) { return law.contact_time(m_star, r_star, v); });
}
StepBound step_bound(const Material& m, Scalar m_star, Scalar r_star, Scalar xi) {
  return step_bound(m, m, m_star, r_star, xi);
}
StepBound step_bound(const Material& a, const Material& b, Scalar m_star, Scalar r_star, Scalar xi) {
  return with_law(a, b, [&](const auto& law) { return law.step_bound(m_star, r_star, xi); });
}

// (python/lsc/__init__.py, _V1_MATERIAL_NAMES, repeats the legacy column.)
const std::vector<MaterialKey>& material_keys() {
  constexpr auto hm = ContactLaw::hertz_mindlin, lin = ContactLaw::linear;
  static const std::vector<MaterialKey> keys = {
      {"youngs", "Pa", &Material::youngs, hm, true, "E"},
      {"poisson", "1", &Material::poisson, hm, true, "nu"},
      {"density", "kg/m^3", &Material::density, std::nullopt, false, "rho"},
      {"friction", "1", &Material::friction, std::nullopt, true, "mu"},
      {"damping", "s", &Material::damping, hm, true, "A_n"},
      {"stiffness", "N/m", &Material::stiffness, lin, true, "k_n"},
      {"restitution", "1", &Material::restitution, lin, true, "e"},
  };
  return keys;
}

const MaterialKey& material_key(const std::string& name) {
  for (const MaterialKey& k : material_keys())
    if (name == k.name) return k;
  throw Error("\"" + name + "\" is not a material parameter");
}

std::optional<Material> walls_if_different(const Material& p, const Material& w) {
  if (!walls_differ(p, w)) return std::nullopt;
  return w;
}

bool walls_differ(const Material& p, const Material& w) {
  for (const MaterialKey& k : material_keys())
    if (k.wall && (!k.law || *k.law == p.law) && p.*k.member != w.*k.member) return true;
  return false;
}

}  // namespace lsc
