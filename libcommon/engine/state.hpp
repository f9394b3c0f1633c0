// The simulation state as structure of arrays: bodies (rigid particles and
// kinematic wall spheres) and their constituent spheres.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "libcommon/base/types.hpp"

namespace lsc {

// The contact law of a material (contact_law.hpp): the visco-elastic
// Hertz-Mindlin law of SPEC §2, or a linear spring-dashpot (a common DEM
// reference; not the paper's).
enum class ContactLaw { hertz_mindlin, linear };

// A material (SPEC §1): the particles' (State::material) and the walls'
// (State::wall_material, the same in the SPEC); mixing is in material.hpp,
// the names in files in material_keys(). Each law reads its own
// parameters: Hertz-Mindlin E, nu and A_n; the linear law k_n and e. Both
// read rho and mu.
struct Material {
  Scalar youngs = 10e6;   // E [Pa]
  Scalar poisson = 0.35;  // nu [-]
  Scalar density = 850;   // rho [kg/m^3]
  Scalar friction = 0.4;  // mu [-]
  Scalar damping = 6e-5;  // A_n [s]
  ContactLaw law = ContactLaw::hertz_mindlin;
  Scalar stiffness = 4000;   // linear law: normal spring k_n [N/m]
  Scalar restitution = 0.4;  // linear law: normal coefficient of restitution e of the dashpot
};

// The mass of a solid sphere of radius r and density rho [kg].
inline Scalar sphere_mass(Scalar density, Scalar r) { return density * 4.0 / 3.0 * kPi * r * r * r; }

// Axis-aligned box; periodic axes wrap, the others are open (walls are made
// of spheres, not planes).
struct Domain {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Ones();
  std::array<bool, 3> periodic{true, false, false};
  Vec3 length() const { return hi - lo; }
};

// Bodies: index b. Kinematic bodies (wall spheres) have a prescribed velocity
// and are never integrated; their mass is stored as +inf.
struct Bodies {
  std::vector<Vec3> x;         // centre of mass [m]
  std::vector<Vec3> v;         // velocity [m/s]
  std::vector<Vec3> w;         // angular velocity, world frame [1/s]
  std::vector<Quat> q;         // orientation, body -> world
  std::vector<Scalar> mass;    // [kg]
  std::vector<Vec3> inertia;   // principal moments of inertia, body frame [kg m^2]
  std::vector<int32_t> first;  // index of the first sphere of the body
  std::vector<int32_t> count;  // number of spheres of the body
  std::vector<uint8_t> kinematic;

  std::size_t size() const { return x.size(); }
};

// Constituent spheres: index s; the spheres of body b are
// first[b] .. first[b] + count[b] - 1.
struct Spheres {
  std::vector<Vec3> x;        // world position [m] (derived from the body)
  std::vector<Scalar> r;      // radius [m]
  std::vector<int32_t> body;  // owning body
  std::vector<Vec3> offset;   // position in the body frame [m]

  std::size_t size() const { return x.size(); }
};

// Tangential spring of each live contact, keyed by the sphere indices
// (i < j); sphere indices are stable for the life of a state (only
// permute_bodies renumbers them, which lsc-fill does while it places).
struct ContactHistory {
  std::vector<int32_t> i, j;
  std::vector<Vec3> spring;  // stored tangential force of the Mindlin spring [N]
};

struct State {
  Domain domain;
  Material material;  // of the particles
  // Of the kinematic (wall) spheres where it differs (walls()); its law and
  // density are the particles'.
  std::optional<Material> wall_material;
  Vec3 gravity{0, 0, -9.81};
  Bodies bodies;
  Spheres spheres;
  ContactHistory history;
  Scalar time = 0;
  int64_t step = 0;

  std::size_t num_bodies() const { return bodies.size(); }
  std::size_t num_spheres() const { return spheres.size(); }
  const Material& walls() const { return wall_material ? *wall_material : material; }
};

// Appends a rigid body made of spheres (offsets in the body frame, about the
// centre of mass) and returns its index. Mass and inertia are computed from
// the spheres (non-overlapping spheres of the given density).
int32_t add_body(State& s, const Vec3& x, const Quat& q, const std::vector<Vec3>& offsets,
                 const std::vector<Scalar>& radii, Scalar density);

// Appends one kinematic (wall) sphere moving with velocity v.
int32_t add_wall_sphere(State& s, const Vec3& x, Scalar radius, const Vec3& v);

// Recomputes sphere world positions from the bodies.
void update_sphere_positions(State& s);

// Puts the bodies in the order `order` (new body k is old body order[k], a
// permutation of all bodies), their spheres following them in their own
// order; the contact history is renumbered (i < j kept, the spring turned
// with the pair). Throws Error when `order` is not a permutation. A
// Simulation built on the state must not be used afterwards (build a new
// one: its lists and neighbour list follow the old order).
void permute_bodies(State& s, const std::vector<int32_t>& order);

// The bodies by their centre's coordinate on `axis` (ties by index). The
// engine gives each thread a contiguous range of bodies, so in this order
// each thread owns a slab across the axis and only the spheres near a slab's
// faces are read by two threads.
std::vector<int32_t> slab_order(const State& s, int axis);

// One touching sphere pair, for output and coarse-graining.
struct Contact {
  int32_t si, sj;  // spheres
  int32_t bi, bj;  // their bodies
  Vec3 point;      // contact point, in the frame of sphere i
  Vec3 force;      // force on i (j gets -force)
  Vec3 shift;      // periodic image of j used: x_j + shift is near x_i
};

// The overlap R_i + R_j - |x_i - x_j - shift| of a contact in state s [m].
inline Scalar overlap(const State& s, const Contact& c) {
  return s.spheres.r[c.si] + s.spheres.r[c.sj] - (s.spheres.x[c.si] - s.spheres.x[c.sj] - c.shift).norm();
}

}  // namespace lsc
