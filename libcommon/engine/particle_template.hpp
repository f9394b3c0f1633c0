// A particle's shape as data: its constituent spheres in the body frame,
// built by a small registry, so that a new shape is one more entry here and
// every stage reads the template, not a number it reinterprets.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "libcommon/engine/state.hpp"

namespace lsc {

// The spheres of one particle, in units of the template's length scale for
// an equivalent diameter d_eq (the diameter of the sphere of the body's
// volume): length(d_eq) = d_eq / cbrt(equivalent), where `equivalent` is
// the body's volume in unit spheres (of diameter 1 in these units). Every
// template lies along its body z axis (body_axis), about its centre of mass.
struct ParticleTemplate {
  std::string shape;          // the registry's name: "sphere", "chain"
  int n = 1;                  // the registry's parameter (chain: its spheres, the paper's AR)
  std::vector<Vec3> offsets;  // sphere centres, body frame
  std::vector<Scalar> radii;
  Scalar equivalent = 1;

  Scalar length(Scalar d_eq) const { return d_eq / std::cbrt(equivalent); }
  // Offsets and radii of the particle of equivalent diameter d_eq.
  void place(Scalar d_eq, std::vector<Vec3>& off, std::vector<Scalar>& rad) const;
  Scalar smallest_radius(Scalar d_eq) const;
  // More than one sphere: the body has an axis (theta_x, the rods' series).
  bool elongated() const { return offsets.size() > 1; }
  // Whether the spheres of a body (offsets in its frame, radii) are this
  // template's at some equivalent diameter, in order, to `rtol` of the
  // template length.
  bool describes(const std::vector<Vec3>& off, const std::vector<Scalar>& rad, Scalar rtol = 1e-9) const;
};

// The capsule about body z that holds a placed particle (place()): `half`
// from the centre to the farthest sphere's end along z, `radius` the
// farthest reach across z; a body turned to axis a then reaches
// |a_k| (half - radius) + radius along world axis k. (A chain: half its
// length and its spheres' radius.)
struct BodyExtent {
  Scalar half, radius;
};
BodyExtent body_extent(const std::vector<Vec3>& off, const std::vector<Scalar>& rad);

// The registry. "chain": n >= 1 touching equal spheres on a line with the
// volume of one sphere of diameter d_eq, so of diameter d_eq / n^(1/3),
// centres one diameter apart (SPEC §1: the paper's rods of aspect ratio n;
// n = 1 a sphere). "sphere": the chain of one. UsageError for another name
// or n (naming particles.shape and particles.aspect_ratio).
ParticleTemplate particle_template(const std::string& shape, int n);
// The names the registry knows, for messages and --help.
const char* particle_shapes();

// The dynamic bodies (particles) of a state: how many, and the index of
// the first (num_bodies() when there is none).
std::size_t particle_count(const State& s);
std::size_t first_particle(const State& s);
// Error starting with `source` naming the first particle of s whose spheres
// are not the template t (describes), unless every one is.
void check_particles_are(const State& s, const ParticleTemplate& t, const std::string& source);

// The body axis in the world frame of a body turned by q (every template
// lies along body z).
inline Vec3 body_axis(const Quat& q) { return q * Vec3::UnitZ(); }

// The chain of n spheres of equivalent diameter d_eq (tests, benchmarks).
inline void rod_shape(Scalar d_eq, int n, std::vector<Vec3>& offsets, std::vector<Scalar>& radii) {
  particle_template("chain", n).place(d_eq, offsets, radii);
}

}  // namespace lsc
