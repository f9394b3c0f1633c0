#include "libcommon/engine/particle_template.hpp"

#include <algorithm>

#include "libcommon/base/cli.hpp"

namespace lsc {

void ParticleTemplate::place(Scalar d_eq, std::vector<Vec3>& off, std::vector<Scalar>& rad) const {
  const Scalar l = length(d_eq);
  off.clear();
  rad.clear();
  for (const Vec3& o : offsets) off.push_back(o * l);
  for (Scalar r : radii) rad.push_back(r * l);
}

Scalar ParticleTemplate::smallest_radius(Scalar d_eq) const {
  return *std::min_element(radii.begin(), radii.end()) * length(d_eq);
}

const char* particle_shapes() { return "\"sphere\" or \"chain\""; }

ParticleTemplate particle_template(const std::string& shape, int n) {
  if (shape != "sphere" && shape != "chain")
    throw UsageError("particles.shape = \"" + shape + "\": not a shape (" + particle_shapes() + ")");
  if (shape == "sphere" && n != 1)
    throw UsageError("particles.shape = \"sphere\" takes particles.aspect_ratio = 1 (got " +
                     std::to_string(n) + "); a chain of spheres is shape = \"chain\"");
  if (n < 1 || n > 50)
    throw UsageError("particles.aspect_ratio (AR) must be an integer in [1, 50] (got " + std::to_string(n) +
                     ")");
  ParticleTemplate t;
  t.shape = shape;
  t.n = n;
  t.equivalent = static_cast<Scalar>(n);  // n unit spheres
  t.radii.assign(n, 0.5);
  for (int k = 0; k < n; ++k) t.offsets.emplace_back(0, 0, k - 0.5 * (n - 1));
  return t;
}

}  // namespace lsc
