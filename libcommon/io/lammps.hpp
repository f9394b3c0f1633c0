// LAMMPS/LIGGGHTS text formats, for interchange with the peers and OVITO:
// data files (a state: particles, rods as molecules, wall spheres) and text
// dumps (per constituent sphere, and per rod with centre, orientation and
// length). Units SI (LAMMPS `units si`).
#pragma once
#include <iosfwd>
#include <string>

#include "libcommon/engine/state.hpp"

namespace lsc {

// Atom types of the data files: particle spheres and wall spheres.
inline constexpr int kParticleType = 1, kWallType = 2;

// A data file for `atom_style hybrid sphere molecular`:
//   Atoms # hybrid: id type x y z diameter density molecule ix iy iz
//   Velocities:     id vx vy vz wx wy wz
// Every constituent sphere is an atom; the spheres of a rod share a
// molecule ID (body + 1), single spheres and walls have molecule 0.
// Positions are wrapped into the box with image flags; velocities are
// those of the sphere centres (v + w x r) and w the body's.
// granular = true: LIGGGHTS' `atom_style granular` layout instead
// ("Atoms # granular": id type diameter density x y z ix iy iz), spheres only.
void write_lammps_data(std::ostream& out, const State& s, const std::string& title, bool granular = false);

// Reads a data file written so, or a LAMMPS/LIGGGHTS `sphere`/`granular`
// one ("Atoms # sphere": id type diameter density x y z [ix iy iz]). Type 2
// atoms become kinematic wall spheres moving with their velocity, the
// others particles: one rigid body per molecule ID > 0, one sphere body per
// atom of molecule 0. Material and gravity come from `base` (its domain
// periodicity is kept; the box replaces its bounds). Refuses (Error naming
// `origin` and the line) a malformed or truncated file (Atoms or
// Velocities), non-finite numbers, a density other than
// base.material.density, duplicate atom IDs, a triclinic box and bond
// topology; other sections (Masses) are skipped.
State read_lammps_data(std::istream& in, const std::string& origin, const State& base);

// One frame of a LAMMPS text dump: per constituent sphere (id mol type x y
// z vx vy vz radius) or per particle (id type x y z vx vy vz quatw quati
// quatj quatk shapex shapey shapez: the quaternion body to world, the rod
// axis along body z; the shape as full lengths, LAMMPS's convention:
// shapex = shapey = the sphere diameter, shapez = the rod's tip-to-tip
// length; single spheres have shape d d d). OVITO maps these column names
// to Orientation and Aspherical Shape (which it halves into semi-axes).
void write_lammps_dump_spheres(std::ostream& out, const State& s, int64_t step);
void write_lammps_dump_particles(std::ostream& out, const State& s, int64_t step);

}  // namespace lsc
