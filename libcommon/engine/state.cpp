#include "libcommon/engine/state.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

namespace lsc {

namespace {
void push_body(State& s, const Vec3& x, const Quat& q, Scalar mass, const Vec3& inertia, int32_t count,
               bool kinematic, const Vec3& v) {
  Bodies& b = s.bodies;
  b.x.push_back(x);
  b.v.push_back(v);
  b.w.push_back(Vec3::Zero());
  b.q.push_back(q.normalized());
  b.mass.push_back(mass);
  b.inertia.push_back(inertia);
  b.first.push_back(static_cast<int32_t>(s.spheres.size()));
  b.count.push_back(count);
  b.kinematic.push_back(kinematic ? 1 : 0);
}
}  // namespace

int32_t add_body(State& s, const Vec3& x, const Quat& q, const std::vector<Vec3>& offsets,
                 const std::vector<Scalar>& radii, Scalar density) {
  if (offsets.empty() || offsets.size() != radii.size())
    throw Error("add_body: need one radius per sphere offset");
  // Mass and centre of mass of the union of non-overlapping spheres.
  Scalar mass = 0;
  Vec3 com = Vec3::Zero();
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const Scalar m = sphere_mass(density, radii[k]);
    mass += m;
    com += m * offsets[k];
  }
  com /= mass;
  // Inertia tensor about the COM: solid spheres (2/5 m r^2) + parallel axis.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const Scalar m = sphere_mass(density, radii[k]);
    const Vec3 d = offsets[k] - com;
    inertia += m * (0.4 * radii[k] * radii[k] + d.squaredNorm()) * Eigen::Matrix3d::Identity() -
               m * d * d.transpose();
  }
  // Principal frame: offsets are stored in it and q maps it to the world.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  Eigen::Matrix3d axes = eig.eigenvectors();
  if (axes.determinant() < 0) axes.col(0) = -axes.col(0);
  // Keep the given body frame where it is already principal (e.g. a chain
  // along z), so callers can reason about the axis they chose.
  if ((inertia - Eigen::Matrix3d(inertia.diagonal().asDiagonal())).norm() <= 1e-12 * inertia.norm())
    axes.setIdentity();
  const Vec3 moments = (axes.transpose() * inertia * axes).diagonal();
  const int32_t id = static_cast<int32_t>(s.bodies.size());
  const Quat qb = q * Quat(axes);
  push_body(s, x + q * com, qb, mass, moments, static_cast<int32_t>(radii.size()), false, Vec3::Zero());
  for (std::size_t k = 0; k < radii.size(); ++k) {
    const Vec3 off = axes.transpose() * (offsets[k] - com);
    s.spheres.x.push_back(s.bodies.x.back() + qb * off);
    s.spheres.r.push_back(radii[k]);
    s.spheres.body.push_back(id);
    s.spheres.offset.push_back(off);
  }
  return id;
}

int32_t add_wall_sphere(State& s, const Vec3& x, Scalar radius, const Vec3& v) {
  const Scalar inf = std::numeric_limits<Scalar>::infinity();
  const int32_t id = static_cast<int32_t>(s.bodies.size());
  push_body(s, x, Quat::Identity(), inf, Vec3::Constant(inf), 1, true, v);
  s.spheres.x.push_back(x);
  s.spheres.r.push_back(radius);
  s.spheres.body.push_back(id);
  s.spheres.offset.push_back(Vec3::Zero());
  return id;
}

void update_sphere_positions(State& s) {
  const Bodies& b = s.bodies;
  Spheres& sp = s.spheres;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const int32_t k = sp.body[i];
    sp.x[i] = b.count[k] == 1 ? b.x[k] : Vec3(b.x[k] + b.q[k] * sp.offset[i]);
  }
}

void permute_bodies(State& s, const std::vector<int32_t>& order) {
  const Bodies& b = s.bodies;
  const std::size_t nb = b.size();
  std::vector<uint8_t> seen(nb, 0);
  if (order.size() != nb) throw Error("permute_bodies: the order does not list every body once");
  for (int32_t k : order) {
    if (k < 0 || static_cast<std::size_t>(k) >= nb || seen[k])
      throw Error("permute_bodies: the order does not list every body once");
    seen[k] = 1;
  }
  State o;
  Bodies& ob = o.bodies;
  Spheres& os = o.spheres;
  std::vector<int32_t> new_sphere(s.num_spheres());
  for (std::size_t n = 0; n < nb; ++n) {
    const int32_t k = order[n];
    push_body(o, b.x[k], b.q[k], b.mass[k], b.inertia[k], b.count[k], b.kinematic[k] != 0, b.v[k]);
    ob.q.back() = b.q[k];  // as stored (push_body normalises)
    ob.w.back() = b.w[k];
    for (int32_t i = b.first[k]; i < b.first[k] + b.count[k]; ++i) {
      new_sphere[i] = static_cast<int32_t>(os.size());
      os.x.push_back(s.spheres.x[i]);
      os.r.push_back(s.spheres.r[i]);
      os.body.push_back(static_cast<int32_t>(n));
      os.offset.push_back(s.spheres.offset[i]);
    }
  }
  // The spring is the tangential force on i: swapping i and j turns it.
  ContactHistory& h = s.history;
  for (std::size_t c = 0; c < h.i.size(); ++c) {
    int32_t i = new_sphere[h.i[c]], j = new_sphere[h.j[c]];
    if (i > j) {
      std::swap(i, j);
      h.spring[c] = -h.spring[c];
    }
    h.i[c] = i;
    h.j[c] = j;
  }
  s.bodies = std::move(ob);
  s.spheres = std::move(os);
}

std::vector<int32_t> slab_order(const State& s, int axis) {
  std::vector<int32_t> order(s.num_bodies());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int32_t>(k);
  const auto& x = s.bodies.x;
  std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t c) { return x[a][axis] < x[c][axis]; });
  return order;
}

}  // namespace lsc
