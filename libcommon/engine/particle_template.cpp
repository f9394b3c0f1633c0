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

bool ParticleTemplate::describes(const std::vector<Vec3>& off, const std::vector<Scalar>& rad,
                                 Scalar rtol) const {
  if (off.size() != offsets.size() || rad.size() != radii.size() || rad.empty()) return false;
  const Scalar l = rad[0] / radii[0];  // the body's template length
  for (std::size_t k = 0; k < off.size(); ++k)
    if ((off[k] - offsets[k] * l).norm() > rtol * l || std::abs(rad[k] - radii[k] * l) > rtol * l)
      return false;
  return true;
}

BodyExtent body_extent(const std::vector<Vec3>& off, const std::vector<Scalar>& rad) {
  BodyExtent e{0, 0};
  for (std::size_t k = 0; k < off.size(); ++k) {
    e.half = std::max(e.half, std::abs(off[k].z()) + rad[k]);
    e.radius = std::max(e.radius, std::hypot(off[k].x(), off[k].y()) + rad[k]);
  }
  return e;
}

std::size_t particle_count(const State& s) {
  return static_cast<std::size_t>(std::count(s.bodies.kinematic.begin(), s.bodies.kinematic.end(), 0));
}

std::size_t first_particle(const State& s) {
  const auto it = std::find(s.bodies.kinematic.begin(), s.bodies.kinematic.end(), 0);
  return static_cast<std::size_t>(it - s.bodies.kinematic.begin());
}

void check_particles_are(const State& s, const ParticleTemplate& t, const std::string& source) {
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  for (std::size_t b = 0; b < s.num_bodies(); ++b) {
    if (s.bodies.kinematic[b]) continue;
    const auto k0 = s.spheres.offset.begin() + s.bodies.first[b];
    off.assign(k0, k0 + s.bodies.count[b]);
    const auto r0 = s.spheres.r.begin() + s.bodies.first[b];
    rad.assign(r0, r0 + s.bodies.count[b]);
    if (!t.describes(off, rad))
      throw Error(source + ": body " + std::to_string(b) + " (" + std::to_string(off.size()) +
                  " spheres) is not a " + t.shape + " of " + std::to_string(t.n) +
                  "; one shape per state, named by particles.shape and particles.aspect_ratio");
  }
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
