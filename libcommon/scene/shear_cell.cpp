#include "libcommon/scene/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "libcommon/base/cli.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/engine/rigid_body.hpp"

namespace lsc {

std::vector<Scalar> generate_diameters(const SceneConfig& c) {
  std::mt19937_64 rng(static_cast<uint64_t>(c.seed));
  std::uniform_real_distribution<Scalar> u(c.mean_diameter * (1 - c.spread),
                                           c.mean_diameter * (1 + c.spread));
  std::vector<Scalar> d(c.count);
  for (Scalar& v : d) v = u(rng);
  return d;
}

State make_cell(const SceneConfig& c) {
  State s;
  s.material = c.material;
  s.wall_material = walls_if_different(c.material, c.walls());
  s.gravity = Vec3(0, 0, -c.gravity);
  const Scalar dp = c.wall_diameter;
  const Vec3 L = c.cell_length();
  const int nx = static_cast<int>(std::lround(c.size[0]));
  const int nz = static_cast<int>(std::lround(c.size[2]));
  s.domain.lo = Vec3(0, -L[1] / 2 - dp, -dp);
  s.domain.hi = Vec3(L[0], L[1] / 2 + dp, L[2]);
  s.domain.periodic = {true, false, false};
  const Scalar ywall = L[1] / 2;
  // Bottom halves: rows j at y = (j + 1/2) h inside the side walls, h = d_p
  // (square) or sqrt(3)/2 d_p with the odd rows shifted by half a sphere in
  // x (triangular); the rows j = 0 and -1 beside the split carry
  // split_row_density spheres per lattice spacing; side walls: columns at
  // y = +-Ly/2 from z = 0 up to Lz, on the same x lattice.
  const bool triangular = c.wall_lattice == "triangular";
  const Scalar h = triangular ? std::sqrt(Scalar(3)) / 2 * dp : dp;
  const int rows_half = static_cast<int>(std::ceil(ywall / h));
  for (int i = 0; i < nx; ++i) {
    for (int m = 0; m <= rows_half; ++m)
      for (int sign : {-1, 1}) {
        const int j = sign > 0 ? m : -(m + 1), per = m == 0 ? c.split_row_density : 1;
        const Scalar y = (j + 0.5) * h;
        // Up to the side wall, leaving no gap a particle could fall through.
        if (std::abs(y) >= ywall - 0.25 * dp) continue;
        for (int q = 0; q < per; ++q) {
          const Scalar x = (i + (triangular && (j & 1) ? 0.0 : 0.5) + Scalar(q) / per) * L[0] / nx;
          add_wall_sphere(s, Vec3(x, y, 0), dp / 2, Vec3::Zero());
        }
      }
    for (int k = 0; k < nz; ++k)
      for (int sign : {-1, 1})
        add_wall_sphere(s, Vec3((i + 0.5) * L[0] / nx, sign * ywall, k * dp), dp / 2, Vec3::Zero());
  }
  return s;
}

namespace {
// Uniform random rotation (Shoemake 1992).
Quat random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<Scalar> u(0, 1);
  const Scalar u1 = u(rng), u2 = 2 * kPi * u(rng), u3 = 2 * kPi * u(rng);
  const Scalar a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)).normalized();
}

// The spheres of a state hashed into cells of size h (x periodic over Lx):
// whether a sphere at x would overlap none of them.
class PlacementHash {
 public:
  PlacementHash(const State& s, Scalar Lx, Scalar h, Scalar max_height)
      : s_(s),
        Lx_(Lx),
        h_(h),
        hx_(std::max(1, static_cast<int>(Lx / h))),
        hy_(static_cast<int>((s.domain.hi[1] - s.domain.lo[1]) / h) + 1),
        hz_(static_cast<int>((max_height - s.domain.lo[2]) / h) + 2),
        grid_(static_cast<std::size_t>(hx_) * hy_ * hz_) {
    for (std::size_t m = 0; m < s.num_spheres(); ++m) insert(static_cast<int32_t>(m));
  }
  void insert(int32_t sphere) {
    int ix, iy, iz;
    key(s_.spheres.x[sphere], ix, iy, iz);
    grid_[(static_cast<std::size_t>(iz) * hy_ + iy) * hx_ + ix].push_back(sphere);
  }
  bool free_at(const Vec3& x, Scalar r) const {
    int ix, iy, iz;
    key(x, ix, iy, iz);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ((ix + dx) % hx_ + hx_) % hx_, jy = iy + dy, jz = iz + dz;
          if (jy < 0 || jy >= hy_ || jz < 0 || jz >= hz_) continue;
          for (int32_t m : grid_[(static_cast<std::size_t>(jz) * hy_ + jy) * hx_ + jx])
            if (minimum_image(x - s_.spheres.x[m], s_.domain).norm() < r + s_.spheres.r[m]) return false;
        }
    return true;
  }

 private:
  void key(const Vec3& x, int& ix, int& iy, int& iz) const {
    ix = static_cast<int>(std::floor(x[0] / Lx_ * hx_));
    ix = ((ix % hx_) + hx_) % hx_;
    iy = std::clamp(static_cast<int>((x[1] - s_.domain.lo[1]) / h_), 0, hy_ - 1);
    iz = std::clamp(static_cast<int>((x[2] - s_.domain.lo[2]) / h_), 0, hz_ - 1);
  }
  const State& s_;
  Scalar Lx_, h_;
  int hx_, hy_, hz_;
  std::vector<std::vector<int32_t>> grid_;
};
}  // namespace

std::size_t place_particles(State& s, const SceneConfig& c, const std::vector<Scalar>& diameters,
                            std::size_t first, Scalar max_height) {
  std::mt19937_64 rng(static_cast<uint64_t>(c.seed) * 7919 + 17);
  std::uniform_real_distribution<Scalar> u(0, 1);
  const Scalar dp = c.wall_diameter;
  const Vec3 L = c.cell_length();
  const Scalar ymax = L[1] / 2 - dp / 2;  // inner face of the side walls
  const Scalar zmin = dp / 2;             // top of the bottom wall spheres
  // The overlap check: a hash of the placed spheres with cells of the largest
  // sphere diameter present.
  Scalar rmax = dp / 2;
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  const ParticleTemplate shape = c.particle();
  for (Scalar d : diameters) {
    shape.place(d, off, rad);
    rmax = std::max(rmax, *std::max_element(rad.begin(), rad.end()));
  }
  PlacementHash hash(s, L[0], 2 * rmax, max_height);

  // Random sequential addition in a layer that rises as it fills: try
  // positions in [z_lo, z_lo + band], raise z_lo after repeated failures
  // (a band of three mean diameters per sphere of a particle).
  const Scalar band = 3 * c.mean_diameter * static_cast<Scalar>(shape.offsets.size());
  Scalar z_lo = zmin;
  for (std::size_t n = first; n < diameters.size(); ++n) {
    shape.place(diameters[n], off, rad);
    const auto [half, across] = body_extent(off, rad);
    int failures = 0;
    for (;;) {
      const Quat q = random_rotation(rng);
      const Vec3 axis = body_axis(q);
      // Keep the whole body between the side walls and above the bottom.
      const Scalar ey = std::abs(axis[1]) * (half - across) + across;
      const Scalar ez = std::abs(axis[2]) * (half - across) + across;
      if (ymax - ey <= -ymax + ey) throw Error("fill: the cell is too narrow for the particles");
      // Candidate heights in [z_lo + ez, z_lo + ez + band], below the top.
      const Scalar top = std::min(z_lo + ez + band, max_height - ez);
      if (top < z_lo + ez) {
        if (z_lo + 2 * across > max_height) return n - first;  // full up to the top
        if (++failures > 50) {                                 // too steep for what is left: try higher up
          z_lo += 0.25 * c.mean_diameter;
          failures = 0;
        }
        continue;
      }
      const Vec3 x(u(rng) * L[0], (-ymax + ey) + u(rng) * 2 * (ymax - ey),
                   z_lo + ez + u(rng) * (top - z_lo - ez));
      bool ok = true;
      for (std::size_t k = 0; k < off.size() && ok; ++k) ok = hash.free_at(x + q * off[k], rad[k]);
      if (ok) {
        const int32_t b = add_body(s, x, q, off, rad, c.material.density);
        for (int32_t k = s.bodies.first[b]; k < s.bodies.first[b] + s.bodies.count[b]; ++k) hash.insert(k);
        break;
      }
      if (++failures > 50) {
        z_lo += 0.25 * c.mean_diameter;
        failures = 0;
      }
    }
  }
  return diameters.size() - first;
}

int wall_side(const State& s, int32_t b) {
  if (!s.bodies.kinematic[b]) return 0;
  return s.bodies.x[b][1] < 0 ? 1 : -1;
}

void set_wall_velocities(State& s, Scalar v0) {
  for (std::size_t b = 0; b < s.num_bodies(); ++b)
    if (s.bodies.kinematic[b]) s.bodies.v[b] = Vec3(0.5 * v0 * wall_side(s, static_cast<int32_t>(b)), 0, 0);
}

WallForces wall_forces(const State& s, const std::vector<Vec3>& sphere_forces) {
  WallForces w;
  for (std::size_t k = 0; k < s.num_spheres(); ++k) {
    const int side = wall_side(s, s.spheres.body[k]);
    if (side > 0) w.lower += sphere_forces[k];
    if (side < 0) w.upper += sphere_forces[k];
  }
  return w;
}

void apply_physics(State& s, const SceneConfig& c) {
  const Scalar scale = c.material.density / s.material.density;
  for (std::size_t k = 0; k < s.num_bodies(); ++k)
    if (!s.bodies.kinematic[k] && scale != 1) {
      s.bodies.mass[k] *= scale;
      s.bodies.inertia[k] *= scale;
    }
  s.material = c.material;
  s.wall_material = walls_if_different(c.material, c.walls());
  s.gravity = Vec3(0, 0, -c.gravity);
}

Scalar min_particle_radius(const State& s) {
  Scalar r = std::numeric_limits<Scalar>::infinity();
  for (std::size_t k = 0; k < s.num_spheres(); ++k)
    if (!s.bodies.kinematic[s.spheres.body[k]]) r = std::min(r, s.spheres.r[k]);
  return r;
}

StepRadii step_radii(const SceneConfig& c, const std::vector<Scalar>& diameters) {
  if (diameters.empty()) throw Error("no particles to place");
  const auto [lo, hi] = std::minmax_element(diameters.begin(), diameters.end());
  const ParticleTemplate t = c.particle();
  std::vector<Vec3> off;
  std::vector<Scalar> rad;
  t.place(*hi, off, rad);
  return {t.smallest_radius(*lo), *std::max_element(rad.begin(), rad.end()), c.wall_diameter / 2};
}

StepRadii step_radii(const SceneConfig& c, const State& s) {
  StepRadii r{min_particle_radius(s), 0, 0};
  if (!std::isfinite(r.smallest)) throw Error("the state holds no particles");
  for (std::size_t k = 0; k < s.num_spheres(); ++k) {
    Scalar& largest = s.bodies.kinematic[s.spheres.body[k]] ? r.wall : r.largest;
    largest = std::max(largest, s.spheres.r[k]);
  }
  if (r.wall == 0) r.wall = c.wall_diameter / 2;
  return r;
}

Guards scene_guards(const SceneConfig& c) {
  const Vec3 L = c.cell_length();
  Guards g;
  g.interval = 100;
  g.max_overlap = c.max_overlap;
  g.max_speed = kSpeedLimitFactor * std::max(c.shear_speed, std::sqrt(2 * c.gravity * L[2]));
  g.lo = Vec3(-std::numeric_limits<Scalar>::infinity(), -L[1] / 2, -c.wall_diameter / 2);
  g.hi = Vec3(std::numeric_limits<Scalar>::infinity(), L[1] / 2, std::numeric_limits<Scalar>::infinity());
  return g;
}

Scalar max_relative_overlap(const State& s) {
  NeighborList nl;  // skin 0: exactly the overlapping pairs
  nl.build(s);
  Scalar worst = 0;
  for (std::size_t i = 0; i + 1 < nl.row.size(); ++i)
    for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p) {
      const int32_t j = nl.col[p];
      const Scalar d = (s.spheres.x[i] - s.spheres.x[j] - nl.shift[p]).norm();
      const Scalar xi = s.spheres.r[i] + s.spheres.r[j] - d;
      worst = std::max(worst, xi / std::min(s.spheres.r[i], s.spheres.r[j]));
    }
  return worst;
}

}  // namespace lsc

#include "libcommon/base/overlap.hpp"

namespace lsc {

Scalar bed_height(const State& s, const SceneConfig& c) {
  const Vec3 L = c.cell_length();
  const Scalar dz = c.mean_diameter / 4;
  const Scalar y0 = -L[1] / 2 + c.wall_diameter / 2, y1 = -y0;
  Scalar ztop = 0;
  for (std::size_t k = 0; k < s.num_spheres(); ++k)
    if (!s.bodies.kinematic[s.spheres.body[k]]) ztop = std::max(ztop, s.spheres.x[k][2] + s.spheres.r[k]);
  const int n = static_cast<int>(std::ceil(ztop / dz)) + 1;
  std::vector<Scalar> vol(n, 0);
  const Vec3 period(L[0], 0, 0);
  for (std::size_t k = 0; k < s.num_spheres(); ++k) {
    if (s.bodies.kinematic[s.spheres.body[k]]) continue;
    const Vec3& x = s.spheres.x[k];
    const Scalar r = s.spheres.r[k];
    const int a = std::max(0, static_cast<int>(std::floor((x[2] - r) / dz)));
    const int b = std::min(n - 1, static_cast<int>(std::floor((x[2] + r) / dz)));
    for (int m = a; m <= b; ++m)
      vol[m] += sphere_box_volume_periodic(x, r, Vec3(0, y0, m * dz), Vec3(L[0], y1, (m + 1) * dz), period,
                                           {true, false, false});
  }
  const Scalar slab = L[0] * (y1 - y0) * dz;
  std::vector<Scalar> z(n), phi(n);
  for (int m = 0; m < n; ++m) {
    z[m] = (m + 0.5) * dz;
    phi[m] = vol[m] / slab;
  }
  return bed_height(z, phi);
}

Scalar bed_height(const std::vector<Scalar>& z, const std::vector<Scalar>& phi) {
  const std::size_t n = std::min(z.size(), phi.size());
  Scalar total = 0;
  for (std::size_t i = 0; i < n; ++i) total += std::max(Scalar(0), phi[i]);
  if (!(total > 0)) return kNaN;
  // Bulk: rows between 10 % and 50 % of the material from the bottom.
  Scalar cum = 0, bulk = 0;
  int rows = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Scalar p = std::max(Scalar(0), phi[i]);
    cum += p;
    if (cum >= 0.1 * total && cum - p <= 0.5 * total) {
      bulk += p;
      ++rows;
    }
  }
  bulk /= std::max(rows, 1);
  const Scalar half = 0.5 * bulk;
  // Highest row with phi >= bulk / 2, then interpolate to the crossing above it.
  for (std::size_t i = n; i-- > 0;)
    if (phi[i] >= half) {
      if (i + 1 >= n) return z[i];
      const Scalar t = (phi[i] - half) / (phi[i] - phi[i + 1]);  // linear interpolation
      return z[i] + t * (z[i + 1] - z[i]);
    }
  return kNaN;
}

}  // namespace lsc
