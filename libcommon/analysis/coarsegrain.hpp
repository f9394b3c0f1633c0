// Coarse-grained continuum fields (SPEC §3) on a y-z grid of cells, each cell
// spanning the whole x length of the domain (x is periodic in the LSC, so a
// cell's share of a sphere summed over its x images is its share of the
// infinite slab R x [y0, y1] x [z0, z1]).
//
// Per cell c of volume V = Lx hy hz (all sums over particle spheres s, wall
// spheres excluded; V_sc = exact volume of sphere s inside cell c):
//   phi_c   = sum_s V_sc / V
//   m_sc    = m_b(s) V_sc / V_b(s)         (the body's mass shared by volume)
//   v_c     = sum_s m_sc v_s / sum_s m_sc  (v_s = v_b + w_b x (x_s - x_b))
//   sk_c    = sum_s m_sc (v_s - v_c) (x) (v_s - v_c) / V             (kinetic)
//   sc_c    = sum_b sum_{contacts k of b} f_bk (x) (x_b - p_k) L_c / V  (contact)
//             f_bk the force on body b at contact point p_k, x_b its centre of
//             mass, L_c the fraction of the segment x_b -> p_k inside the cell;
//             a particle-particle contact has two pieces (f on i, -f on j), a
//             particle-wall contact only the particle's piece
//   sigma_c = sk_c + sc_c,  P_c = (sigma_xx + sigma_yy + sigma_zz) / 3
// Compression is positive: two spheres pushed apart along y give sigma_yy > 0.
// Tensors are stored as 9 components, row-major: T[3a + b] = T_ab, with
// T_ab = sum f_a l_b (contact part; it is not symmetric in general).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "libcommon/analysis/band_fit.hpp"
#include "libcommon/base/statistics.hpp"
#include "libcommon/engine/state.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"

namespace lsc {

// Uniform y-z grid; cell (iy, iz) has flat index c = iy * nz + iz (row-major
// [ny][nz], as the datasets of fields.h5).
struct Grid {
  Scalar x_length = 1;    // Lx: the x extent of every cell [m]
  Scalar y0 = 0, z0 = 0;  // lower corner [m]
  Scalar hy = 1, hz = 1;  // cell size [m]
  int ny = 1, nz = 1;
  std::size_t size() const { return std::size_t(ny) * std::size_t(nz); }
  Scalar cell_volume() const { return x_length * hy * hz; }
  std::vector<Scalar> y_edges() const;    // ny + 1
  std::vector<Scalar> z_edges() const;    // nz + 1
  std::vector<Scalar> y_centres() const;  // ny
  std::vector<Scalar> z_centres() const;  // nz
};

// The default cell size: cfg.cg_cell_size, or when 0 a quarter of the mean
// diameter (AR = 1) or half the constituent-sphere diameter <d> / AR^(1/3).
Scalar default_cell_size(const SceneConfig& cfg);

// The default grid for a state of the LSC: y in [-Ly/2, Ly/2] (Ly from the
// config) cut into the smallest odd number of cells no wider than
// `cell_size` (odd: one column is centred on the split y = 0); z from 0 up
// to the top of the domain or of the highest particle sphere, whichever is
// higher, extended down below 0 if a particle sphere reaches there, cut into
// cells no taller than `cell_size`. x length: the domain's.
Grid default_grid(const State& s, const SceneConfig& cfg, Scalar cell_size);

// One snapshot's fields, flat arrays over cells c (tensors: 9 per cell).
struct Fields {
  std::vector<Scalar> phi;             // [n]       packing fraction
  std::vector<Scalar> mass;            // [n]       particle mass in the cell [kg]
  std::vector<Scalar> v;               // [n * 3]   momentum-weighted velocity; NaN where mass = 0
  std::vector<Scalar> stress_kinetic;  // [n * 9]   [Pa]
  std::vector<Scalar> stress_contact;  // [n * 9]
  std::vector<Scalar> stress;          // [n * 9]   kinetic + contact
  std::vector<Scalar> pressure;        // [n]       tr(stress) / 3
  Scalar outside_volume = 0;           // particle volume outside the grid [m^3]
  Scalar particle_volume = 0;          // total particle-sphere volume [m^3]
};

// The fields a cell carries in fields.h5, one descriptor each: the name of
// its datasets (/snapshots/<name>, /average/<name> and <name>_std), its
// values per cell, units, meaning and member of Fields. The writer
// (write_fields) goes through this one list, and a test checks that
// docs/hdf5-schema.md documents each; the VTK export and the Python module
// read every dataset of the grid's shape, whatever its name.
struct FieldDescriptor {
  const char* name;
  int components;  // 1, 3 (a vector) or 9 (a tensor, row-major)
  const char* units;
  const char* meaning;
  std::vector<Scalar> Fields::*values;
};
const std::vector<FieldDescriptor>& field_descriptors();

// How a sphere's volume and a branch piece are shared among the cells
// (coarsegrain.method): kExact (overlap volumes and crossing lengths, SPEC
// §3), kCentre (point binning: all to the cell of the sphere centre, the
// branch piece to the cell of the body centre), kLucy (a 2-D Lucy kernel of
// radius kernel_radius sampled at the cell centres).
enum class CgMethod { kExact, kCentre, kLucy };
CgMethod cg_method(const SceneConfig& cfg);
// Where a contact's branch vector starts (coarsegrain.branch): the body's
// centre of mass (kBody) or the constituent sphere's centre (kSphere).
enum class CgBranch { kBody, kSphere };
CgBranch cg_branch(const SceneConfig& cfg);
// coarsegrain.kernel_radius, or when 0 the mean diameter <d>; a radius with
// another method is refused (UsageError). The cell-centre sum of the kernel
// conserves a sphere's volume to 0.06 % on cells of c/4, to about 2 % on c/2.
Scalar cg_kernel_radius(const SceneConfig& cfg);

// Coarse-grains snapshots of one system. The static parts (radii, sphere ->
// body map, offsets, masses, which bodies are walls, the domain) come from
// `statics`; the motion and contacts are passed per call. Periodic axes of
// the domain other than x (y in tests) are handled by periodic images; along
// x every cell spans the whole length. OpenMP over fixed blocks of spheres and
// contacts: the result does not depend on the thread count.
class CoarseGrainer {
 public:
  CoarseGrainer(const State& statics, const Grid& grid, CgMethod method = CgMethod::kExact,
                Scalar kernel_radius = 0, CgBranch branch = CgBranch::kBody);

  const Grid& grid() const { return grid_; }

  // Body centres, velocities, angular velocities (world frame), orientations.
  Fields compute(const std::vector<Vec3>& x, const std::vector<Vec3>& v, const std::vector<Vec3>& w,
                 const std::vector<Quat>& q, const std::vector<Contact>& contacts) const;
  Fields compute(const State& s, const std::vector<Contact>& contacts) const {
    return compute(s.bodies.x, s.bodies.v, s.bodies.w, s.bodies.q, contacts);
  }

 private:
  struct Work;  // one call's intermediate arrays (coarsegrain.cpp)
  void share_volumes(Work& k) const;
  void mass_and_velocity(const Work& k, Fields& f) const;
  void kinetic_stress(Work& k, const Fields& f) const;
  void contact_stress(Work& k) const;
  void total_stress(const Work& k, Fields& f) const;

  Grid grid_;
  CgMethod method_;
  Scalar kernel_radius_;
  CgBranch branch_;
  Domain domain_;
  std::vector<Scalar> radius_, sphere_mass_;  // per sphere; mass share m_b V_s / V_b
  std::vector<int32_t> body_;
  std::vector<Vec3> offset_;
  std::vector<int32_t> particle_spheres_;  // spheres of dynamic bodies
  std::vector<uint8_t> wall_;              // per body
};

// Window statistics over snapshots: mean and standard deviation (population,
// 1/n) of every field, element by element; NaN entries (velocity of an empty
// cell) are left out, and the result is NaN where no snapshot had a value.
class FieldsAccumulator {
 public:
  void add(const Fields& f);
  std::size_t count() const { return n_; }
  Fields mean() const;
  Fields stddev() const;

 private:
  Fields collect(std::vector<Scalar> (ElementwiseStats::*get)() const) const;
  ElementwiseStats phi_, mass_, v_, sk_, sc_, s_, p_;
  std::size_t n_ = 0;
};

// The shear-band fit (band_fit.hpp) of every z row of one snapshot's or a
// window's fields: v_x(y) against the wall speed v0.
std::vector<BandFit> fit_band_rows(const Grid& g, const Fields& f, Scalar v0);
// The mean width of those fits over the middle layer H/3 .. 2H/3 of a bed of
// height H (mean_band_width).
BandWidth middle_band_width(const Grid& g, const std::vector<BandFit>& fits, Scalar H);

// x-y averaged packing fraction of each z row: sum_y phi(y, z) hy / (ny hy).
std::vector<Scalar> row_mean_phi(const Grid& g, const std::vector<Scalar>& phi);

// Indices of the snapshots whose time lies in the averaging window
// [cfg.window_begin, cfg.window_end]. Throws lsc::Error, starting with
// `where` (the file the times came from), when there is none.
std::vector<int64_t> window_snapshots(const std::vector<Scalar>& times, const SceneConfig& cfg,
                                      const std::string& where);

// The window a run gives (coarsegrain.window = "run"), from its snapshot
// times and per-step series, up to its last snapshot. With a stop rule
// (shear.stop_steady_strain): the rule's window, the last stop_steady_strain
// of wall travel, from `steady_from` on if the rule stopped the run there
// (its /final attribute; NaN: none), as lsc-shear records it. Without: from
// the later of the first snapshot plus shear.min_strain_before_window of
// wall travel and the steady state of the per-step series (steady_state_of;
// the profiles test more series and flag a window before theirs). Throws
// lsc::Error, starting with `where`, when those series are not steady or the
// window would hold fewer than two snapshots.
struct RunWindow {
  Scalar begin, end;
  std::string rule;  // how it was found, for the log
};
RunWindow run_window(const std::vector<Scalar>& times, const Series& series, const SceneConfig& cfg,
                     Scalar steady_from, const std::string& where);

}  // namespace lsc
