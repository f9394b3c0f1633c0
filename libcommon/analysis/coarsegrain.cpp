#include "libcommon/analysis/coarsegrain.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/overlap.hpp"
#include "libcommon/engine/particle_template.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/stages.hpp"
#include "libcommon/scene/steady.hpp"

namespace lsc {

namespace {

constexpr int kBlocks = 32;  // fixed work split: results independent of the thread count

Scalar ball_volume(Scalar r) { return 4.0 / 3.0 * kPi * r * r * r; }  // (4/3) pi r^3

// Integer image range k (shift k * L) for which [lo + kL, hi + kL] meets [a, b].
void image_range(bool periodic, Scalar length, Scalar lo, Scalar hi, Scalar a, Scalar b, int& k0, int& k1) {
  if (!periodic) {
    k0 = k1 = 0;
    return;
  }
  k0 = static_cast<int>(std::ceil((a - hi) / length));
  k1 = static_cast<int>(std::floor((b - lo) / length));
}

// Block [begin, end) of n items split into kBlocks parts.
std::size_t block_begin(std::size_t n, int b) { return n * std::size_t(b) / kBlocks; }

// One sphere's volume inside one cell (the "exact" method; for the others
// the volume the method gives the cell).
struct Share {
  int32_t cell;
  int32_t sphere;  // index into the particle-sphere list
  Scalar volume;
};

// One cell's weight of a branch piece: the fraction of the piece's f (x) l
// that the cell receives, times its volume over Lx hy hz.
struct Piece {
  int32_t cell;
  Scalar frac;
};

// The 2-D Lucy kernel of radius c in the y-z plane, normalised to 1 over the
// plane: W(rho) = 5 / (pi c^2) (1 + 3 q) (1 - q)^3, q = rho / c < 1 (Lucy
// 1977, Astron. J. 82, 1013; as a coarse-graining function: Weinhart et al.
// 2012, Granular Matter 14, 289, Eq. (4), here integrated over x).
Scalar lucy(Scalar rho, Scalar c) {
  const Scalar q = rho / c;
  return q >= 1 ? 0 : 5 / (kPi * c * c) * (1 + 3 * q) * (1 - q) * (1 - q) * (1 - q);
}

// The cells [i0, i1] along one axis whose centres lie in [lo, hi], clamped to the grid.
void centre_range(Scalar lo, Scalar hi, Scalar origin, Scalar h, int n, int& i0, int& i1) {
  i0 = std::max(0, static_cast<int>(std::ceil((lo - origin) / h - 0.5)));
  i1 = std::min(n - 1, static_cast<int>(std::floor((hi - origin) / h - 0.5)));
}

// "exact": V(sphere ∩ cell) of the ball at y-z centre (cy, cz), radius r;
// x spans the whole ball (all x images of the cell). Returns the sum.
Scalar exact_shares(const Grid& g, Scalar cy, Scalar cz, Scalar r, int32_t i, std::vector<Share>& out) {
  const Scalar vs_ball = ball_volume(r);
  const int iy0 = std::max(0, static_cast<int>(std::floor((cy - r - g.y0) / g.hy)));
  const int iy1 = std::min(g.ny - 1, static_cast<int>(std::floor((cy + r - g.y0) / g.hy)));
  const int iz0 = std::max(0, static_cast<int>(std::floor((cz - r - g.z0) / g.hz)));
  const int iz1 = std::min(g.nz - 1, static_cast<int>(std::floor((cz + r - g.z0) / g.hz)));
  // Whole sphere inside one cell (in y and z): no geometry needed.
  const bool single = iy0 == iy1 && iz0 == iz1 && cy - r >= g.y0 + iy0 * g.hy &&
                      cy + r <= g.y0 + (iy0 + 1) * g.hy && cz - r >= g.z0 + iz0 * g.hz &&
                      cz + r <= g.z0 + (iz0 + 1) * g.hz;
  Scalar inside = 0;
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int iz = iz0; iz <= iz1; ++iz) {
      // Exact sphere-box overlap (Strobl et al. 2016, overlap.hpp).
      const Scalar vol =
          single ? vs_ball
                 : sphere_box_volume(Vec3(0, cy, cz), r, Vec3(-2 * r, g.y0 + iy * g.hy, g.z0 + iz * g.hz),
                                     Vec3(2 * r, g.y0 + (iy + 1) * g.hy, g.z0 + (iz + 1) * g.hz));
      if (vol <= 0) continue;
      out.push_back({iy * g.nz + iz, i, vol});
      inside += vol;
    }
  return inside;
}

// "centre": the whole ball to the cell that holds its centre.
Scalar centre_shares(const Grid& g, Scalar cy, Scalar cz, Scalar r, int32_t i, std::vector<Share>& out) {
  const int iy = static_cast<int>(std::floor((cy - g.y0) / g.hy)),
            iz = static_cast<int>(std::floor((cz - g.z0) / g.hz));
  if (iy < 0 || iy >= g.ny || iz < 0 || iz >= g.nz) return 0;
  out.push_back({iy * g.nz + iz, i, ball_volume(r)});
  return ball_volume(r);
}

// "lucy": V_s W(|r_c - x_s|) hy hz to every cell centre r_c within the
// kernel radius c (phi_c = sum_s V_s W / Lx).
Scalar lucy_shares(const Grid& g, Scalar cy, Scalar cz, Scalar r, Scalar c, int32_t i,
                   std::vector<Share>& out) {
  int iy0, iy1, iz0, iz1;
  centre_range(cy - c, cy + c, g.y0, g.hy, g.ny, iy0, iy1);
  centre_range(cz - c, cz + c, g.z0, g.hz, g.nz, iz0, iz1);
  Scalar inside = 0;
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int iz = iz0; iz <= iz1; ++iz) {
      const Scalar dy = g.y0 + (iy + 0.5) * g.hy - cy, dz = g.z0 + (iz + 0.5) * g.hz - cz;
      const Scalar vol = ball_volume(r) * lucy(std::hypot(dy, dz), c) * g.hy * g.hz;
      if (vol <= 0) continue;
      out.push_back({iy * g.nz + iz, i, vol});
      inside += vol;
    }
  return inside;
}

// "exact": the piece a0 -> a0 + d split over the cells it crosses by length:
// the parameters t in (0, 1) where it crosses a cell face, then one piece
// per sub-segment, in the cell of its midpoint.
void exact_pieces(const Grid& g, const Vec3& a0, const Vec3& d, std::vector<Scalar>& ts,
                  std::vector<Piece>& out) {
  ts.clear();
  ts.push_back(0);
  ts.push_back(1);
  if (d.y() != 0) {
    const Scalar lo = std::min(a0.y(), a0.y() + d.y()), hi = std::max(a0.y(), a0.y() + d.y());
    const int m0 = std::max(0, static_cast<int>(std::ceil((lo - g.y0) / g.hy)));
    const int m1 = std::min(g.ny, static_cast<int>(std::floor((hi - g.y0) / g.hy)));
    for (int m = m0; m <= m1; ++m) {
      const Scalar t = (g.y0 + m * g.hy - a0.y()) / d.y();
      if (t > 0 && t < 1) ts.push_back(t);
    }
  }
  if (d.z() != 0) {
    const Scalar lo = std::min(a0.z(), a0.z() + d.z()), hi = std::max(a0.z(), a0.z() + d.z());
    const int m0 = std::max(0, static_cast<int>(std::ceil((lo - g.z0) / g.hz)));
    const int m1 = std::min(g.nz, static_cast<int>(std::floor((hi - g.z0) / g.hz)));
    for (int m = m0; m <= m1; ++m) {
      const Scalar t = (g.z0 + m * g.hz - a0.z()) / d.z();
      if (t > 0 && t < 1) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    const Scalar frac = ts[k + 1] - ts[k];  // length fraction of this sub-segment
    if (frac <= 0) continue;
    const Scalar tm = 0.5 * (ts[k] + ts[k + 1]);
    const Scalar ym = a0.y() + tm * d.y(), zm = a0.z() + tm * d.z();
    const int iy = static_cast<int>(std::floor((ym - g.y0) / g.hy));
    const int iz = static_cast<int>(std::floor((zm - g.z0) / g.hz));
    if (iy < 0 || iy >= g.ny || iz < 0 || iz >= g.nz) continue;
    out.push_back({iy * g.nz + iz, frac});
  }
}

// "centre": the whole piece to the cell of the body centre a0.
void centre_pieces(const Grid& g, const Vec3& a0, std::vector<Piece>& out) {
  const int iy = static_cast<int>(std::floor((a0.y() - g.y0) / g.hy));
  const int iz = static_cast<int>(std::floor((a0.z() - g.z0) / g.hz));
  if (iy >= 0 && iy < g.ny && iz >= 0 && iz < g.nz) out.push_back({iy * g.nz + iz, 1});
}

// "lucy": hy hz int_0^1 W(|r_c - (a0 + t d)|) dt for every cell centre r_c
// within c of the piece (Weinhart et al. 2012, Eq. (6)), by 5-point
// Gauss-Legendre quadrature.
void lucy_pieces(const Grid& g, const Vec3& a0, const Vec3& d, Scalar c, std::vector<Piece>& out) {
  static constexpr Scalar t[5] = {0.046910077030668, 0.230765344947158, 0.5, 0.769234655052842,
                                  0.953089922969332};
  static constexpr Scalar w[5] = {0.118463442528095, 0.239314335249683, 0.284444444444444, 0.239314335249683,
                                  0.118463442528095};
  int iy0, iy1, iz0, iz1;
  centre_range(std::min(a0.y(), a0.y() + d.y()) - c, std::max(a0.y(), a0.y() + d.y()) + c, g.y0, g.hy, g.ny,
               iy0, iy1);
  centre_range(std::min(a0.z(), a0.z() + d.z()) - c, std::max(a0.z(), a0.z() + d.z()) + c, g.z0, g.hz, g.nz,
               iz0, iz1);
  for (int iy = iy0; iy <= iy1; ++iy)
    for (int iz = iz0; iz <= iz1; ++iz) {
      const Scalar yc = g.y0 + (iy + 0.5) * g.hy, zc = g.z0 + (iz + 0.5) * g.hz;
      Scalar sum = 0;
      for (int k = 0; k < 5; ++k)
        sum += w[k] * lucy(std::hypot(yc - a0.y() - t[k] * d.y(), zc - a0.z() - t[k] * d.z()), c);
      if (sum > 0) out.push_back({iy * g.nz + iz, sum * g.hy * g.hz});
    }
}

}  // namespace

// ---- Grid ----

std::vector<Scalar> Grid::y_edges() const {
  std::vector<Scalar> e(ny + 1);
  for (int i = 0; i <= ny; ++i) e[i] = y0 + i * hy;
  return e;
}
std::vector<Scalar> Grid::z_edges() const {
  std::vector<Scalar> e(nz + 1);
  for (int i = 0; i <= nz; ++i) e[i] = z0 + i * hz;
  return e;
}
std::vector<Scalar> Grid::y_centres() const {
  std::vector<Scalar> e(ny);
  for (int i = 0; i < ny; ++i) e[i] = y0 + (i + 0.5) * hy;
  return e;
}
std::vector<Scalar> Grid::z_centres() const {
  std::vector<Scalar> e(nz);
  for (int i = 0; i < nz; ++i) e[i] = z0 + (i + 0.5) * hz;
  return e;
}

const std::vector<FieldDescriptor>& field_descriptors() {
  static const std::vector<FieldDescriptor> list{
      {"phi", 1, "1", "packing fraction (SPEC §3)", &Fields::phi},
      {"v", 3, "m/s", "momentum-weighted velocity", &Fields::v},
      {"stress", 9, "Pa", "stress, kinetic + contact", &Fields::stress},
      {"stress_contact", 9, "Pa", "its contact part", &Fields::stress_contact},
      {"stress_kinetic", 9, "Pa", "its kinetic part", &Fields::stress_kinetic},
      {"pressure", 1, "Pa", "tr(stress) / 3", &Fields::pressure},
  };
  return list;
}

Scalar default_cell_size(const SceneConfig& cfg) {
  if (cfg.cg_cell_size > 0) return cfg.cg_cell_size;
  // Each of the middle layer's three slices (H/9 thick: 4.7-5.1 mm in the
  // spheres' beds, 6-8 mm in the rods') holds two rows or more: a quarter
  // of the diameter for spheres (1.9 mm, the accuracy sweep's reference;
  // half of it left one row per slice, whose pressure followed the wall
  // layering), half the smallest constituent-sphere diameter for rods
  // (d / AR^(1/3) for a chain of AR).
  const ParticleTemplate t = cfg.particle();
  if (!t.elongated()) return 0.25 * cfg.mean_diameter;
  return t.smallest_radius(cfg.mean_diameter);
}

Grid default_grid(const State& s, const SceneConfig& cfg, Scalar cell_size) {
  if (!(std::isfinite(cell_size) && cell_size > 0))
    throw UsageError("cell size must be a positive finite number (got " + std::to_string(cell_size) + ")");
  Grid g;
  g.x_length = s.domain.length().x();
  const Scalar ly = cfg.cell_length().y();
  g.ny = static_cast<int>(std::ceil(ly / cell_size * (1 - 1e-12)));
  if (g.ny % 2 == 0) ++g.ny;  // odd: a column centred on y = 0
  g.hy = ly / g.ny;
  g.y0 = -0.5 * ly;
  Scalar zlo = 0, zhi = std::max(s.domain.hi.z(), cfg.cell_length().z());
  for (std::size_t k = 0; k < s.num_spheres(); ++k) {
    if (s.bodies.kinematic[s.spheres.body[k]]) continue;
    zlo = std::min(zlo, s.spheres.x[k].z() - s.spheres.r[k]);
    zhi = std::max(zhi, s.spheres.x[k].z() + s.spheres.r[k]);
  }
  if (zlo < 0) zlo = -cell_size * std::ceil(-zlo / cell_size);  // whole cells below 0
  g.nz = std::max(1, static_cast<int>(std::ceil((zhi - zlo) / cell_size * (1 - 1e-12))));
  g.hz = (zhi - zlo) / g.nz;
  g.z0 = zlo;
  return g;
}

// ---- CoarseGrainer ----

CgMethod cg_method(const SceneConfig& cfg) {
  if (cfg.cg_method == "exact") return CgMethod::kExact;
  if (cfg.cg_method == "centre") return CgMethod::kCentre;
  if (cfg.cg_method == "lucy") return CgMethod::kLucy;
  throw UsageError("coarsegrain.method = \"" + cfg.cg_method +
                   "\": must be \"exact\", \"centre\" or \"lucy\"");
}

CgBranch cg_branch(const SceneConfig& cfg) {
  if (cfg.cg_branch == "body") return CgBranch::kBody;
  if (cfg.cg_branch == "sphere") return CgBranch::kSphere;
  throw UsageError("coarsegrain.branch = \"" + cfg.cg_branch + "\": must be \"body\" or \"sphere\"");
}

Scalar cg_kernel_radius(const SceneConfig& cfg) {
  require(cfg.cg_kernel_radius == 0 || cfg.cg_method == "lucy", "coarsegrain.kernel_radius",
          "applies only to coarsegrain.method = \"lucy\"", cfg.cg_kernel_radius);
  return cfg.cg_kernel_radius > 0 ? cfg.cg_kernel_radius : cfg.mean_diameter;
}

CoarseGrainer::CoarseGrainer(const State& st, const Grid& grid, CgMethod method, Scalar kernel_radius,
                             CgBranch branch)
    : grid_(grid),
      method_(method),
      kernel_radius_(kernel_radius),
      branch_(branch),
      domain_(st.domain),
      radius_(st.spheres.r),
      body_(st.spheres.body),
      offset_(st.spheres.offset),
      wall_(st.bodies.kinematic) {
  if (!(grid.ny > 0 && grid.nz > 0 && grid.hy > 0 && grid.hz > 0 && grid.x_length > 0 &&
        std::isfinite(grid.y0) && std::isfinite(grid.z0)))
    throw Error("coarse-graining grid: cell counts and sizes must be positive");
  if (method == CgMethod::kLucy && !(kernel_radius > 0))
    throw Error("coarse-graining: the Lucy kernel needs a positive radius");
  const std::size_t nb = st.num_bodies(), ns = st.num_spheres();
  std::vector<Scalar> body_volume(nb, 0);
  for (std::size_t k = 0; k < ns; ++k) body_volume[body_[k]] += ball_volume(radius_[k]);
  sphere_mass_.assign(ns, 0);
  for (std::size_t k = 0; k < ns; ++k) {
    const int32_t b = body_[k];
    if (wall_[b]) continue;
    sphere_mass_[k] = st.bodies.mass[b] * ball_volume(radius_[k]) / body_volume[b];  // m_b V_s / V_b
    particle_spheres_.push_back(static_cast<int32_t>(k));
  }
}

// The arrays of one compute() call: inputs, sphere motion, and the per-block
// sums of each pass (a fixed split, summed in block order: the result does
// not depend on the thread count).
struct CoarseGrainer::Work {
  const std::vector<Vec3>& x;
  const std::vector<Quat>& q;
  const std::vector<Contact>& contacts;
  Scalar ytop, ztop, ly, lz;
  bool py, pz;
  std::vector<Vec3> xs{}, vs{};                   // particle spheres' positions and velocities
  std::vector<std::vector<Share>> shares{};       // per block: sphere-cell volumes
  std::vector<std::vector<Scalar>> acc{};         // per block, per cell: V, m, m v (5)
  std::vector<Scalar> outside{};                  // per block: volume outside the grid
  std::vector<std::vector<Scalar>> kin{}, con{};  // per block, per cell: 6 and 9 stress sums
};

Fields CoarseGrainer::compute(const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                              const std::vector<Vec3>& w, const std::vector<Quat>& q,
                              const std::vector<Contact>& contacts) const {
  const Grid& g = grid_;
  if (x.size() != wall_.size() || v.size() != x.size() || w.size() != x.size() || q.size() != x.size())
    throw Error("coarse-graining: body arrays do not match the static state");
  Work k{x,
         q,
         contacts,
         g.y0 + g.ny * g.hy,
         g.z0 + g.nz * g.hz,
         domain_.length().y(),
         domain_.length().z(),
         domain_.periodic[1],
         domain_.periodic[2]};
  // Sphere positions and velocities: x_s = x_b + q_b o_s, v_s = v_b + w_b x (x_s - x_b).
  const std::size_t np = particle_spheres_.size();
  k.xs.resize(np);
  k.vs.resize(np);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < np; ++i) {
    const int32_t s = particle_spheres_[i], b = body_[s];
    const Vec3 arm = q[b] * offset_[s];
    k.xs[i] = x[b] + arm;
    k.vs[i] = v[b] + w[b].cross(arm);
  }
  Fields f;
  share_volumes(k);
  mass_and_velocity(k, f);
  kinetic_stress(k, f);
  contact_stress(k);
  total_stress(k, f);
  return f;
}

// Pass 1: each sphere's volume shared among the cells; per block volume,
// mass and momentum per cell.
void CoarseGrainer::share_volumes(Work& k) const {
  const Grid& g = grid_;
  const std::size_t nc = g.size(), np = particle_spheres_.size();
  k.shares.assign(kBlocks, {});
  k.acc.assign(kBlocks, {});
  k.outside.assign(kBlocks, 0);
#pragma omp parallel for schedule(dynamic)
  for (int blk = 0; blk < kBlocks; ++blk) {
    std::vector<Share>& sh = k.shares[blk];
    std::vector<Scalar>& a = k.acc[blk];
    a.assign(nc * 5, 0);
    for (std::size_t i = block_begin(np, blk); i < block_begin(np, blk + 1); ++i) {
      const int32_t s = particle_spheres_[i];
      const Scalar r = radius_[s], vs_ball = ball_volume(r);
      const Scalar rho = sphere_mass_[s] / vs_ball;
      const Scalar reach = method_ == CgMethod::kLucy ? kernel_radius_ : r;
      const Vec3& xs = k.xs[i];
      const std::size_t first = sh.size();
      Scalar inside = 0;
      int ky0, ky1, kz0, kz1;
      image_range(k.py, k.ly, xs.y() - reach, xs.y() + reach, g.y0, k.ytop, ky0, ky1);
      image_range(k.pz, k.lz, xs.z() - reach, xs.z() + reach, g.z0, k.ztop, kz0, kz1);
      for (int ky = ky0; ky <= ky1; ++ky)
        for (int kz = kz0; kz <= kz1; ++kz) {
          const Scalar cy = xs.y() + ky * k.ly, cz = xs.z() + kz * k.lz;
          const int32_t id = static_cast<int32_t>(i);
          inside += method_ == CgMethod::kExact    ? exact_shares(g, cy, cz, r, id, sh)
                    : method_ == CgMethod::kCentre ? centre_shares(g, cy, cz, r, id, sh)
                                                   : lucy_shares(g, cy, cz, r, kernel_radius_, id, sh);
        }
      for (std::size_t e = first; e < sh.size(); ++e) {
        const int32_t c = sh[e].cell;
        const Scalar vol = sh[e].volume, m = rho * vol;  // m_sc = m_s V_sc / V_s
        a[5 * c] += vol;
        a[5 * c + 1] += m;
        a[5 * c + 2] += m * k.vs[i].x();
        a[5 * c + 3] += m * k.vs[i].y();
        a[5 * c + 4] += m * k.vs[i].z();
      }
      k.outside[blk] += std::max(Scalar(0), vs_ball - inside);
    }
  }
}

// phi = sum V_sc / V and v = sum m v / sum m (SPEC §3) from pass 1.
void CoarseGrainer::mass_and_velocity(const Work& k, Fields& f) const {
  const std::size_t nc = grid_.size();
  f.phi.assign(nc, 0);
  f.mass.assign(nc, 0);
  f.v.assign(nc * 3, 0);
  std::vector<Scalar> mom(nc * 3, 0);
  for (int blk = 0; blk < kBlocks; ++blk) {
    const std::vector<Scalar>& a = k.acc[blk];
    for (std::size_t c = 0; c < nc; ++c) {
      f.phi[c] += a[5 * c];
      f.mass[c] += a[5 * c + 1];
      for (int d = 0; d < 3; ++d) mom[3 * c + d] += a[5 * c + 2 + d];
    }
    f.outside_volume += k.outside[blk];
  }
  for (int32_t s : particle_spheres_) f.particle_volume += ball_volume(radius_[s]);
  const Scalar vcell = grid_.cell_volume();
  for (std::size_t c = 0; c < nc; ++c) {
    f.phi[c] /= vcell;
    for (int d = 0; d < 3; ++d) f.v[3 * c + d] = f.mass[c] > 0 ? mom[3 * c + d] / f.mass[c] : kNaN;
  }
}

// Pass 2: kinetic stress sum m_sc dv (x) dv / V (6 independent components per block).
void CoarseGrainer::kinetic_stress(Work& k, const Fields& f) const {
  const std::size_t nc = grid_.size();
  k.kin.assign(kBlocks, {});
#pragma omp parallel for schedule(dynamic)
  for (int blk = 0; blk < kBlocks; ++blk) {
    std::vector<Scalar>& a = k.kin[blk];
    a.assign(nc * 6, 0);
    for (const Share& e : k.shares[blk]) {
      const int32_t s = particle_spheres_[e.sphere];
      const Scalar m = sphere_mass_[s] / ball_volume(radius_[s]) * e.volume;
      const Scalar* vc = &f.v[3 * e.cell];
      const Vec3& v = k.vs[e.sphere];
      const Vec3 dv(v.x() - vc[0], v.y() - vc[1], v.z() - vc[2]);
      Scalar* t = &a[6 * e.cell];
      t[0] += m * dv.x() * dv.x();
      t[1] += m * dv.y() * dv.y();
      t[2] += m * dv.z() * dv.z();
      t[3] += m * dv.x() * dv.y();
      t[4] += m * dv.x() * dv.z();
      t[5] += m * dv.y() * dv.z();
    }
  }
}

// Contact stress: pieces x_b -> p with force f_b on body b, split over cells
// by length; x_b the body's centre of mass or (CgBranch::kSphere) the
// contact sphere's centre.
void CoarseGrainer::contact_stress(Work& k) const {
  const Grid& g = grid_;
  const std::size_t nc = g.size(), nk = k.contacts.size();
  k.con.assign(kBlocks, {});
#pragma omp parallel for schedule(dynamic)
  for (int blk = 0; blk < kBlocks; ++blk) {
    std::vector<Scalar>& a = k.con[blk];
    a.assign(nc * 9, 0);
    std::vector<Scalar> ts;
    std::vector<Piece> pieces;
    // sigma_c += f_b (x) l L_c / V for the piece x_b -> p (SPEC §3; Weinhart et al. 2012, Eq. (6)).
    auto piece = [&](const Vec3& xb, const Vec3& p, const Vec3& fb) {
      const Vec3 l = xb - p;  // branch piece from the contact point to the centre
      if (l.squaredNorm() == 0) return;
      const Vec3 d = p - xb;
      const Scalar reach = method_ == CgMethod::kLucy ? kernel_radius_ : 0;
      int ky0, ky1, kz0, kz1;
      image_range(k.py, k.ly, std::min(xb.y(), p.y()) - reach, std::max(xb.y(), p.y()) + reach, g.y0, k.ytop,
                  ky0, ky1);
      image_range(k.pz, k.lz, std::min(xb.z(), p.z()) - reach, std::max(xb.z(), p.z()) + reach, g.z0, k.ztop,
                  kz0, kz1);
      for (int ky = ky0; ky <= ky1; ++ky)
        for (int kz = kz0; kz <= kz1; ++kz) {
          const Vec3 a0 = xb + Vec3(0, ky * k.ly, kz * k.lz);
          pieces.clear();
          if (method_ == CgMethod::kExact)
            exact_pieces(g, a0, d, ts, pieces);
          else if (method_ == CgMethod::kCentre)
            centre_pieces(g, a0, pieces);
          else
            lucy_pieces(g, a0, d, kernel_radius_, pieces);
          for (const Piece& e : pieces) {
            Scalar* t = &a[9 * std::size_t(e.cell)];
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c) t[3 * r + c] += e.frac * fb[r] * l[c];  // f_a l_b L_c
          }
        }
    };
    auto start = [&](int32_t b, int32_t s) {
      return branch_ == CgBranch::kBody ? k.x[b] : Vec3(k.x[b] + k.q[b] * offset_[s]);
    };
    for (std::size_t n = block_begin(nk, blk); n < block_begin(nk, blk + 1); ++n) {
      const Contact& c = k.contacts[n];
      if (!wall_[c.bi]) piece(start(c.bi, c.si), c.point, c.force);
      if (!wall_[c.bj]) piece(start(c.bj, c.sj) + c.shift, c.point, -c.force);
    }
  }
}

// sigma = (kinetic + contact sums) / V and P = tr(sigma) / 3 (SPEC §3).
void CoarseGrainer::total_stress(const Work& k, Fields& f) const {
  const std::size_t nc = grid_.size();
  f.stress_kinetic.assign(nc * 9, 0);
  f.stress_contact.assign(nc * 9, 0);
  for (int blk = 0; blk < kBlocks; ++blk)
    for (std::size_t c = 0; c < nc; ++c) {
      const Scalar* t = &k.kin[blk][6 * c];
      Scalar* s = &f.stress_kinetic[9 * c];
      s[0] += t[0];
      s[4] += t[1];
      s[8] += t[2];
      s[1] += t[3];
      s[3] += t[3];
      s[2] += t[4];
      s[6] += t[4];
      s[5] += t[5];
      s[7] += t[5];
      for (int e = 0; e < 9; ++e) f.stress_contact[9 * c + e] += k.con[blk][9 * c + e];
    }
  const Scalar vcell = grid_.cell_volume();
  f.stress.resize(nc * 9);
  f.pressure.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    for (int e = 0; e < 9; ++e) {
      f.stress_kinetic[9 * c + e] /= vcell;
      f.stress_contact[9 * c + e] /= vcell;
      f.stress[9 * c + e] = f.stress_kinetic[9 * c + e] + f.stress_contact[9 * c + e];
    }
    const Scalar* s = &f.stress[9 * c];
    f.pressure[c] = (s[0] + s[4] + s[8]) / 3;  // P = tr(sigma) / 3
  }
}

// ---- FieldsAccumulator ----

void FieldsAccumulator::add(const Fields& f) {
  phi_.add(f.phi);
  mass_.add(f.mass);
  v_.add(f.v);
  sk_.add(f.stress_kinetic);
  sc_.add(f.stress_contact);
  s_.add(f.stress);
  p_.add(f.pressure);
  ++n_;
}

Fields FieldsAccumulator::collect(std::vector<Scalar> (ElementwiseStats::*get)() const) const {
  Fields f;
  f.phi = (phi_.*get)();
  f.mass = (mass_.*get)();
  f.v = (v_.*get)();
  f.stress_kinetic = (sk_.*get)();
  f.stress_contact = (sc_.*get)();
  f.stress = (s_.*get)();
  f.pressure = (p_.*get)();
  return f;
}

Fields FieldsAccumulator::mean() const { return collect(&ElementwiseStats::mean); }
Fields FieldsAccumulator::stddev() const { return collect(&ElementwiseStats::stddev); }

// ---- bed height ----

std::vector<Scalar> row_mean_phi(const Grid& g, const std::vector<Scalar>& phi) {
  std::vector<Scalar> r(g.nz, 0);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int iz = 0; iz < g.nz; ++iz) r[iz] += phi[std::size_t(iy) * g.nz + iz] / g.ny;
  return r;
}

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::vector<Scalar> vx_of(const Fields& f) {
  std::vector<Scalar> vx(f.pressure.size());
  for (std::size_t c = 0; c < vx.size(); ++c) vx[c] = f.v[3 * c];
  return vx;
}

}  // namespace

std::vector<BandFit> fit_band_rows(const Grid& g, const Fields& f, Scalar v0) {
  return fit_band(g.y_centres(), g.nz, f.phi, vx_of(f), v0);
}

BandWidth middle_band_width(const Grid& g, const std::vector<BandFit>& fits, Scalar H) {
  return mean_band_width(fits, g.z_centres(), H / 3, 2 * H / 3);
}

std::vector<int64_t> window_snapshots(const std::vector<Scalar>& times, const SceneConfig& cfg,
                                      const std::string& where) {
  if (times.empty()) throw Error(where + ": no snapshots");
  std::vector<int64_t> in_window;
  for (std::size_t k = 0; k < times.size(); ++k)
    if (times[k] >= cfg.window_begin && times[k] <= cfg.window_end) in_window.push_back(int64_t(k));
  if (in_window.empty())
    throw Error(where + ": no snapshot in the averaging window [" + num(cfg.window_begin) + ", " +
                num(cfg.window_end) + "] s (the snapshots span " + num(times.front()) + " .. " +
                num(times.back()) + " s); choose one with --window BEGIN END");
  return in_window;
}

RunWindow run_window(const std::vector<Scalar>& times, const Series& series, const SceneConfig& cfg,
                     Scalar steady_from, const std::string& where) {
  if (times.empty()) throw Error(where + ": no snapshots");
  const Scalar t0 = times.front(), t1 = times.back();
  if (!(cfg.shear_speed > 0))
    throw Error(where + ": coarsegrain.window = \"run\" needs a sheared run (cell.shear_speed > 0)");
  const Scalar d_p_time = cfg.wall_diameter / cfg.shear_speed;  // s per d_p of wall travel
  RunWindow w{t0, t1, ""};
  if (cfg.stop_steady_strain > 0) {
    w.begin = stop_rule_window_begin(cfg, t1, steady_from);
    w.rule = fmt::format("the stop rule's last {:g} d_p", cfg.stop_steady_strain);
    if (w.begin == steady_from) w.rule += fmt::format(", from its steady state at {:.4g} s", steady_from);
  } else {
    const Scalar strain_from = t0 + cfg.min_strain_before_window * d_p_time;
    const SteadyState s = steady_state_of(series);
    if (!std::isfinite(s.steady_from))
      throw Error(
          fmt::format("{}: coarsegrain.window = \"run\": the run ({:.4g}-{:.4g} s) is not steady by its "
                      "end (kinetic energy, contacts, wall force); shear longer or give a window",
                      where, t0, t1));
    w.begin = std::max(strain_from, s.steady_from);
    w.rule = s.steady_from >= strain_from
                 ? fmt::format("from the steady state at {:.4g} s", s.steady_from)
                 : fmt::format("from {:g} d_p of wall travel (steady since {:.4g} s)",
                               cfg.min_strain_before_window, s.steady_from);
  }
  const auto in =
      std::count_if(times.begin(), times.end(), [&](Scalar t) { return t >= w.begin && t <= w.end; });
  if (in < 2)
    throw Error(
        fmt::format("{}: coarsegrain.window = \"run\" ({}): [{:.4g}, {:.4g}] s holds {} of the run's "
                    "snapshots ({:.4g}-{:.4g} s); shear longer or give a window",
                    where, w.rule, w.begin, w.end, in, t0, t1));
  return w;
}

}  // namespace lsc
