// The linear split-bottom shear cell (SPEC §1): particle sizes, the two
// L-shaped walls of spheres, placement of the particles, wall motion.
//
// Geometry: x in [0, Lx) periodic; y in [-Ly/2, Ly/2], split at y = 0;
// the bottom wall-sphere centres lie in the plane z = 0, z up. The wall at
// y < 0 (bottom half y < 0 and the side wall at y = -Ly/2) moves at +V0/2
// in x, the wall at y > 0 at -V0/2.
#pragma once
#include <vector>

#include "libcommon/engine/simulation.hpp"
#include "libcommon/engine/state.hpp"
#include "libcommon/scene/config.hpp"

namespace lsc {

// N equivalent diameters uniform in <d> (1 +- spread), from the seed.
std::vector<Scalar> generate_diameters(const SceneConfig& c);

// An empty LSC state: domain, material, gravity and the wall spheres (at rest).
State make_cell(const SceneConfig& c);

// Places bodies of diameters[first..] (of the template c.particle()) at
// random non-overlapping positions (periodic images checked) with
// isotropically random orientations, in the cell above what is already
// there, rising as it fills, up to `max_height`. Returns how many were placed
// (the rest did not fit this time).
std::size_t place_particles(State& s, const SceneConfig& c, const std::vector<Scalar>& diameters,
                            std::size_t first, Scalar max_height);

// Gives a state (a filled bed) the scene's material and gravity, so that
// what the engine integrates is what the scene says: the masses and moments
// of inertia of the particles scale with the density.
void apply_physics(State& s, const SceneConfig& c);

// Wall velocities for shearing at V0 (0 stops them).
void set_wall_velocities(State& s, Scalar v0);

// +1 for the wall at y < 0, -1 for the wall at y > 0, 0 for particles.
int wall_side(const State& s, int32_t body);

// The total force on each wall (lower: y < 0) from per-sphere forces.
struct WallForces {
  Vec3 lower = Vec3::Zero(), upper = Vec3::Zero();
};
WallForces wall_forces(const State& s, const std::vector<Vec3>& sphere_forces);

// The smallest constituent-sphere radius of the particles.
Scalar min_particle_radius(const State& s);

// The step radii of a state (StepRadii, config.hpp): its smallest and
// largest particle spheres, its largest wall sphere (the scene's wall
// diameter without walls); Error without particles.
StepRadii step_radii(const SceneConfig& c, const State& s);
// The step radii of the particles of these equivalent diameters (all a
// fill will pour) and of the scene's wall spheres.
StepRadii step_radii(const SceneConfig& c, const std::vector<Scalar>& diameters);
// The time step of the scene for state s: plan_time_step at its radii.
inline TimeStepPlan plan_time_step(const SceneConfig& c, const State& s) {
  return plan_time_step(c, step_radii(c, s));
}
inline Scalar scene_time_step(const SceneConfig& c, const State& s) { return plan_time_step(c, s).dt; }

// The run guards of the LSC (simulation.hpp), checked every 100 steps:
// overlaps up to run.max_overlap; speeds up to kSpeedLimitFactor times
// the largest physical speed, max(V0, free fall over the cell height
// sqrt(2 g Lz)); centres inside the side walls' centre planes |y| <= Ly/2
// and above z = -d_p/2 (below the bottom wall spheres' centre plane by half
// a wall sphere): a particle beyond has passed through a wall (the holes
// of the wall lattice are narrower than the smallest particle sphere).
inline constexpr Scalar kSpeedLimitFactor = 10;
Guards scene_guards(const SceneConfig& c);

// The largest overlap between two spheres relative to the smaller radius.
Scalar max_relative_overlap(const State& s);

}  // namespace lsc

namespace lsc {

// The bed-height rule, on a packing-fraction profile phi(z) sampled at
// increasing, equally spaced heights z (row or slab centres): bulk = mean phi
// over the rows between 10 % and 50 % of the integral of phi from the bottom
// (the lower half of the material without the layering at the floor); H =
// the highest z where phi >= bulk / 2, linearly interpolated between the last
// row at or above it and the next row. NaN for an empty profile.
Scalar bed_height(const std::vector<Scalar>& z, const std::vector<Scalar>& phi);

// The filling height H of a state: the rule above on horizontal slabs of
// thickness <d>/4 (exact sphere-slab volumes, full x period, y inside the
// side walls), measured from the plane of the bottom wall-sphere centres
// (z = 0). The coarse-grained fields use the same rule (profiles, fields.h5).
Scalar bed_height(const State& s, const SceneConfig& c);

}  // namespace lsc
