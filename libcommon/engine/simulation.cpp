#include "libcommon/engine/simulation.hpp"

#include <fmt/core.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "libcommon/engine/contact_law.hpp"
#include "libcommon/engine/rigid_body.hpp"

namespace lsc {

// The arrays the pair loop reads and writes (its outputs of type T).
template <class T>
struct PairArrays {
  const Vec3 *x, *v, *w;  // sphere positions and velocities, body angular velocities
  const int32_t* body;
  const Scalar* r;
  const Scalar* inv_mass;     // per body, 0 for walls
  const int32_t *irow, *col;  // the pair's spheres i, j
  const Vec3* shift;
  V3<T>* spring;      // the pairs' Mindlin springs (float: a copy, Simulation::keep_springs)
  V3<T>*f, *ti, *tj;  // per pair: force on i, torques on i and j
};

namespace {
using Index = std::ptrdiff_t;
// Element k of an array of 3-vectors, loaded and stored by its scalars at
// 3k, 3k+1, 3k+2: the form the vectoriser follows (gathers for the
// spheres' data, strided accesses for the pairs').
static_assert(sizeof(Vec3) == 3 * sizeof(Scalar), "Vec3 arrays are read as flat scalars");
static_assert(sizeof(V3<float>) == 3 * sizeof(float), "float vector arrays are read as flat scalars");
template <class T>
[[gnu::always_inline]] inline V3<T> load(const V3<T>* a, int32_t k) {
  const T* s = a->data();
  return {s[3 * k], s[3 * k + 1], s[3 * k + 2]};
}
template <class T>
[[gnu::always_inline]] inline void store(V3<T>* a, int32_t k, const V3<T>& v) {
  T* s = a->data();
  s[3 * k] = v.x();
  s[3 * k + 1] = v.y();
  s[3 * k + 2] = v.z();
}
// Force and torques of the pairs p0 .. p1-1, each from that pair's state
// alone: a loop without branches (a pair not touching gets zero force and
// its spring forgotten by selects), which the compiler vectorises. Never
// inlined: one compiled loop for the first forces of a run and its steps,
// so that the two give the same bits (contracted multiply-adds included).
template <class K>
[[gnu::noinline]] void pair_forces(const PairArrays<typename K::Real>& a, const typename K::Law law,
                                   const typename K::Law wall_law, Scalar dt, int32_t p0, int32_t p1) {
  constexpr bool Friction = K::friction, Rigid = K::rigid;
  using T = typename K::Real;  // the pair's geometry, forces and springs; positions and sums stay double
  const Vec3 *X = a.x, *V = a.v, *W = a.w, *shift = a.shift;
  const int32_t *body = a.body, *irow = a.irow, *col = a.col;
  const Scalar *R = a.r, *IM = a.inv_mass;
  V3<T>*spring = a.spring, *PF = a.f, *PTI = a.ti, *PTJ = a.tj;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
  for (int32_t p = p0; p < p1; ++p) {
    const int32_t i = irow[p], j = col[p];
    // (The difference in double: the pair's geometry relative to it.)
    const V3<T> d = (load(X, i) - load(X, j) - load(shift, p)).template cast<T>();
    const T ri = T(R[i]), rj = T(R[j]);
    const T rsum = ri + rj;
    const T d2 = d.squaredNorm();
    const bool touch = d2 < rsum * rsum;
    const T dist = std::sqrt(d2);
    ContactGeometryT<T> c;
    c.n = d * (T(1) / dist);
    c.xi = touch ? rsum - dist : T(0);
    c.r_star = ri * rj / rsum;
    c.v_rel = (load(V, i) - load(V, j)).template cast<T>();
    if constexpr (K::Law::kNeedsMass) {
      const Scalar inv = IM[Rigid ? body[i] : i] + IM[Rigid ? body[j] : j];  // 0 for walls
      c.m_star = T(1 / (inv > 0 ? inv : Scalar(1)));
    }
    // Lever arms from the centres to the contact point: l_i = R_i - xi/2.
    const T li = ri - T(0.5) * c.xi, lj = rj - T(0.5) * c.xi;
    if constexpr (Friction) {
      const int32_t bi = Rigid ? body[i] : i;
      const int32_t bj = Rigid ? body[j] : j;
      // + w_i x a_i - w_j x a_j
      c.v_rel -= (li * load(W, bi).template cast<T>() + lj * load(W, bj).template cast<T>()).cross(c.n);
    }
    typename K::Law pl = law;
    if constexpr (K::walls) {  // a wall sphere has no inverse mass
      const bool wall = IM[Rigid ? body[i] : i] == 0 || IM[Rigid ? body[j] : j] == 0;
      pl = K::Law::pick(wall, wall_law, law);
    }
    V3<T> sp = load(spring, p);
    const V3<T> f =
        select(touch, pl.template force<Friction, K::damping>(c, T(dt), sp), V3<T>::Zero().eval());
    store(PF, p, f);
    if constexpr (Friction) {
      store(spring, p, select(touch, sp, V3<T>::Zero().eval()));
      const V3<T> t = c.n.cross(f);  // torque about centre i: a_i x f = -l_i n x f
      store(PTI, p, V3<T>(-li * t));
      store(PTJ, p, V3<T>(-lj * t));
    }
  }
}
// The pairs are cut at multiples of kPairBlock: the vectorised pair loop
// then meets each pair at the same place of a vector (main loop, epilogue or
// remainder) for any thread count, so its bits do not depend on it.
constexpr Index kPairBlock = 16;
// One compiled kernel: a contact law (contact_law.hpp) and the effects the
// state calls for (effects_of; Rigid: bodies of several spheres; Walls: the
// walls' own law).
template <class L, bool Friction, bool Damping, bool Rigid, bool Walls, bool Mixed>
struct Kernel {
  using Law = L;
  using Real = std::conditional_t<Mixed, float, Scalar>;  // of the pair loop (set_mixed_precision)
  static constexpr bool friction = Friction, damping = Damping, rigid = Rigid, walls = Walls;
};
// The likely cause named by the guards of a blow-up.
constexpr const char* kStepCause =
    "the time step is too large for the contact (run.dt), or material.damping or material.youngs (or "
    "wall_material's) is too large for it (linear law: material.stiffness, or a small material.restitution)";
}  // namespace

Effects effects_of(const State& s) {
  Effects fx;
  const Material &m = s.material, &w = s.walls();
  fx.walls = walls_differ(m, w);
  auto damped = [](const Material& x) {
    return x.law == ContactLaw::linear ? x.restitution < 1 : x.damping > 0;
  };
  fx.friction = m.friction > 0 || (fx.walls && w.friction > 0);
  fx.damping = damped(m) || (fx.walls && damped(w));
  fx.gravity = s.gravity.squaredNorm() > 0;
  return fx;
}

Simulation::LawVariant Simulation::make_law(const Material& a, const Material& b) {
  return with_law(a, b, [](const auto& law) { return LawVariant(law); });
}

Simulation::Simulation(State& state, Scalar dt, Scalar skin)
    : s_(state),
      dt_(dt),
      fx_(effects_of(state)),
      law_(make_law(state.material, state.material)),
      wall_law_(make_law(state.material, state.walls())) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("time step must be positive and finite");
  if (!(skin >= 0) || !std::isfinite(skin)) throw Error("neighbour skin must be >= 0");
  nl_.skin = skin;
  t0_ = s_.time;
  step0_ = s_.step;
  rigid_ = false;
  const Bodies& b = s_.bodies;
  for (std::size_t k = 0; k < b.size(); ++k) {
    rigid_ |= b.count[k] != 1;
    (b.kinematic[k] ? kinematic_ : dynamic_).push_back(static_cast<int32_t>(k));
  }
  // The spheres of the bodies in body order (each thread owns a range of
  // bodies and their spheres; single-sphere scenes use body k == sphere k).
  int32_t next = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (b.first[k] != next) throw Error("sphere/body order broken");
    next += b.count[k];
  }
  if (static_cast<std::size_t>(next) != s_.num_spheres()) throw Error("sphere/body order broken");
  vp_ = b.v;
  wp_ = b.w;
  // Inverse mass and principal moments, so that the kicks multiply.
  inv_mass_.resize(b.size());
  inv_inertia_.resize(b.size());
  for (std::size_t k = 0; k < b.size(); ++k) {
    inv_mass_[k] = 1 / b.mass[k];
    inv_inertia_[k] = b.inertia[k].cwiseInverse();
  }
  const std::size_t ns = s_.num_spheres();
  if (!rigid_) {
    sf_.assign(ns, Vec3::Zero());
    st_.assign(ns, Vec3::Zero());
  } else {
    sv_.assign(ns, Vec3::Zero());
    bf_.assign(b.size(), Vec3::Zero());
    bt_.assign(b.size(), Vec3::Zero());
    pi_.assign(b.size(), Vec3::Zero());
    rot_.resize(b.size());
    for (std::size_t k = 0; k < b.size(); ++k) rot_[k] = b.q[k].toRotationMatrix();
  }
  update_sphere_positions(s_);
  rebuild_neighbors();
  nl_.import_history(s_.history);
}

void Simulation::wrap_bodies() {
  Bodies& b = s_.bodies;
  const Vec3 lo = s_.domain.lo, len = s_.domain.length();
  bool moved = false;
  for (int a = 0; a < 3; ++a) {
    if (!s_.domain.periodic[a]) continue;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const Scalar w = std::floor((b.x[k][a] - lo[a]) / len[a]);
      if (w != 0) {
        b.x[k][a] -= w * len[a];
        moved = true;
      }
    }
  }
  if (!moved) return;
  if (rigid_)
    update_sphere_kinematics(false);  // the same rule as every step
  else
    update_sphere_positions(s_);
}

void Simulation::rebuild_neighbors() {
  const double t0 = omp_get_wtime();
  if (!rigid_) s_.spheres.x = s_.bodies.x;
  wrap_bodies();
  nl_.build(s_);
  // The work of a body in a step: its spheres' sums over their pairs, the
  // spheres themselves, and its kick (rough weights; only the cut uses them).
  const Bodies& b = s_.bodies;
  body_cost_.assign(b.size() + 1, 0);
  for (std::size_t k = 0; k < b.size(); ++k) {
    const int32_t s0 = b.first[k], s1 = s0 + b.count[k];
    int64_t cost = (nl_.row[s1] - nl_.row[s0]) + (nl_.trow[s1] - nl_.trow[s0]) + 2 * b.count[k];
    if (!b.kinematic[k]) cost += rigid_ ? 24 : 6;
    body_cost_[k + 1] = body_cost_[k] + cost;
  }
  timers.neighbor += omp_get_wtime() - t0;
}

std::pair<Simulation::Index, Simulation::Index> Simulation::thread_bodies() const {
  const Index n = static_cast<Index>(body_cost_.size()) - 1;
  const int nt = omp_get_num_threads(), t = omp_get_thread_num();
  auto bound = [&](int k) {
    if (k == nt) return n;
    const int64_t target = body_cost_[n] * k / nt;
    return static_cast<Index>(std::lower_bound(body_cost_.begin(), body_cost_.end(), target) -
                              body_cost_.begin());
  };
  return {bound(t), bound(t + 1)};
}

// The pairs of a thread's bodies k0 .. k1-1: the rows of their spheres (the
// pairs in which they are the first member), so that the thread computes
// the pairs of its own slab; cut at a multiple of kPairBlock.
std::pair<Simulation::Index, Simulation::Index> Simulation::thread_pairs(Index k0, Index k1) const {
  const Index np = static_cast<Index>(nl_.num_pairs()), nb = static_cast<Index>(s_.bodies.size());
  auto cut = [&](Index k) {
    return k == nb ? np : std::min<Index>(np, nl_.row[sphere_begin(k)] / kPairBlock * kPairBlock);
  };
  return {cut(k0), cut(k1)};
}

bool Simulation::threaded() const { return static_cast<Index>(s_.num_spheres()) > kParallelMin; }

Simulation::Index Simulation::sphere_begin(Index k) const {
  return k < static_cast<Index>(s_.bodies.size()) ? s_.bodies.first[k] : static_cast<Index>(s_.num_spheres());
}

template <>
Simulation::PairOutputs<Scalar>& Simulation::pair_outputs<Scalar>() {
  return po_;
}
template <>
Simulation::PairOutputs<float>& Simulation::pair_outputs<float>() {
  return po32_;
}

template <class T>
void Simulation::keep_springs() {
  if constexpr (!std::is_same_v<T, Scalar>)
    for (std::size_t p = 0; p < spring32_.size(); ++p) nl_.spring[p] = spring32_[p].cast<Scalar>();
}

template <class T>
PairArrays<T> Simulation::pair_arrays() {
  const std::size_t np = nl_.num_pairs();
  PairOutputs<T>& o = pair_outputs<T>();
  forces_in_float_ = !std::is_same_v<T, Scalar>;  // (contacts() reads the last kernel's)
  o.f.resize(np);
  if (fx_.friction) {
    o.ti.resize(np);
    o.tj.resize(np);
  }
  V3<T>* spring;
  if constexpr (std::is_same_v<T, Scalar>) {
    spring = nl_.spring.data();
  } else {  // the list's springs, in float for the loop
    spring32_.resize(np);
    for (std::size_t p = 0; p < np; ++p) spring32_[p] = nl_.spring[p].cast<float>();
    spring = spring32_.data();
  }
  return {rigid_ ? s_.spheres.x.data() : s_.bodies.x.data(),
          rigid_ ? sv_.data() : vp_.data(),
          wp_.data(),
          s_.spheres.body.data(),
          s_.spheres.r.data(),
          inv_mass_.data(),
          nl_.irow.data(),
          nl_.col.data(),
          nl_.shift.data(),
          spring,
          o.f.data(),
          o.ti.data(),
          o.tj.data()};
}

// The forces of the current positions (before a run's first step).
template <class K>
void Simulation::compute_forces() {
  const double t0 = omp_get_wtime();
  const auto pa = pair_arrays<typename K::Real>();
#pragma omp parallel if (threaded())
  {
    const auto [k0, k1] = thread_bodies();
    const auto [p0, p1] = thread_pairs(k0, k1);
    pair_forces<K>(pa, std::get<typename K::Law>(law_), std::get<typename K::Law>(wall_law_), dt_,
                   static_cast<int32_t>(p0), static_cast<int32_t>(p1));
#pragma omp barrier
    sum_forces<K::friction, K::rigid, typename K::Real>(k0, k1);
  }
  keep_springs<typename K::Real>();
  timers.force += omp_get_wtime() - t0;
}

// Sphere i's net force and torque about its centre: its pairs as first
// member (force and torque on i), then those in which it is the second
// member, in increasing p: a fixed order, independent of the thread count.
// Summed in double.
struct ForceTorque {
  Vec3 f, t;
};
template <bool Friction, class T>
inline ForceTorque sphere_sum(const NeighborList& nl, const V3<T>* PF, const V3<T>* PTI, const V3<T>* PTJ,
                              int32_t i) {
  Vec3 f = Vec3::Zero(), t = Vec3::Zero();
  for (int32_t p = nl.row[i]; p < nl.row[i + 1]; ++p) {
    f += PF[p].template cast<Scalar>();
    if constexpr (Friction) t += PTI[p].template cast<Scalar>();
  }
  for (int32_t q = nl.trow[i]; q < nl.trow[i + 1]; ++q) {
    const int32_t p = nl.tpair[q];
    f -= PF[p].template cast<Scalar>();
    if constexpr (Friction) t += PTJ[p].template cast<Scalar>();
  }
  return {f, t};
}

// Rigid body k's net force and torque about its centre of mass, from its
// spheres' pairs without per-sphere sums (fewer stores and loads): the pairs
// of its spheres as first member (lever arm from the pair's sphere), then,
// sphere by sphere, those as second member, in increasing p.
template <bool Friction, class T>
inline ForceTorque body_sum(const NeighborList& nl, const Bodies& b, const Vec3* X, const V3<T>* PF,
                            const V3<T>* PTI, const V3<T>* PTJ, Index k) {
  Vec3 f = Vec3::Zero(), t = Vec3::Zero();
  const int32_t s0 = b.first[k], s1 = s0 + b.count[k];
  for (int32_t p = nl.row[s0]; p < nl.row[s1]; ++p) {
    const Vec3 fp = PF[p].template cast<Scalar>();
    f += fp;
    t += (X[nl.irow[p]] - b.x[k]).cross(fp);
    if constexpr (Friction) t += PTI[p].template cast<Scalar>();
  }
  for (int32_t i = s0; i < s1; ++i) {
    const Vec3 arm = X[i] - b.x[k];
    for (int32_t q = nl.trow[i]; q < nl.trow[i + 1]; ++q) {
      const int32_t p = nl.tpair[q];
      const Vec3 fp = PF[p].template cast<Scalar>();
      f -= fp;
      t -= arm.cross(fp);
      if constexpr (Friction) t += PTJ[p].template cast<Scalar>();
    }
  }
  return {f, t};
}

// The net force and torque of the bodies [k0, k1): per sphere where each
// sphere is a body, per rigid body otherwise (walls included, for the wall
// power). Never inlined, like pair_forces and first_half, which also run
// both before a run's steps and inside them: one compiled copy, so that a
// run in pieces gives the bits of one run.
template <bool Friction, bool Rigid, class T>
[[gnu::noinline]] void Simulation::sum_forces(Index k0, Index k1) {
  const PairOutputs<T>& o = pair_outputs<T>();
  const V3<T>*PF = o.f.data(), *PTI = o.ti.data(), *PTJ = o.tj.data();
  if constexpr (Rigid) {
    for (Index k = k0; k < k1; ++k) {
      const ForceTorque s = body_sum<Friction>(nl_, s_.bodies, s_.spheres.x.data(), PF, PTI, PTJ, k);
      bf_[k] = s.f;
      bt_[k] = s.t;
    }
  } else {
    for (Index i = k0; i < k1; ++i) {
      const ForceTorque s = sphere_sum<Friction>(nl_, PF, PTI, PTJ, static_cast<int32_t>(i));
      sf_[i] = s.f;
      if constexpr (Friction) st_[i] = s.t;
    }
  }
}

template <class T>
std::vector<Vec3> Simulation::sphere_forces(const PairOutputs<T>& o) const {
  std::vector<Vec3> out(s_.num_spheres(), Vec3::Zero());
  if (o.f.size() != nl_.num_pairs()) return out;  // no pair loop on this list yet
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = sphere_sum<false>(nl_, o.f.data(), o.ti.data(), o.tj.data(), static_cast<int32_t>(i)).f;
  return out;
}

std::vector<Vec3> Simulation::sphere_forces() const {
  return forces_in_float_ ? sphere_forces(po32_) : sphere_forces(po_);
}

void Simulation::place_spheres(Index k) {
  const Bodies& b = s_.bodies;
  Spheres& sp = s_.spheres;
  for (int32_t i = b.first[k]; i < b.first[k] + b.count[k]; ++i) {
    const Vec3 arm = rot_[k] * sp.offset[i];
    sp.x[i] = b.x[k] + arm;
    sv_[i] = vp_[k] + wp_[k].cross(arm);  // rigid-body velocity of the sphere centre
  }
}

void Simulation::update_sphere_kinematics(bool rotations) {
  const Index nb = static_cast<Index>(s_.bodies.size());
#pragma omp parallel for schedule(static) if (nb > kParallelMin)
  for (Index k = 0; k < nb; ++k) {
    if (rotations) rot_[k] = s_.bodies.q[k].toRotationMatrix();
    place_spheres(k);
  }
}

// Before the steps of a run: velocities, the forces of the current state
// (once) and the energy guard's reference.
template <class K>
void Simulation::prepare_run() {
  const Bodies& b = s_.bodies;
  // Walls move with their prescribed velocity; bodies start from theirs.
  for (int32_t k : kinematic_) vp_[k] = b.v[k];
  if (!forces_valid_) {
    vp_ = b.v;
    wp_ = b.w;
  }
  // rot_ and the sphere positions (the bodies may have been turned since the last run).
  if constexpr (K::rigid) update_sphere_kinematics(true);
  if (!forces_valid_) {
    compute_forces<K>();
    forces_valid_ = true;
  }
  if (guards_.interval > 0 && !energy_ref_) {
    kinetic0_ = kinetic_energy();
    potential0_ = potential_energy();
    elastic0_ = elastic_energy();
    energy_t0_ = s_.time;
    energy_ref_ = true;
  }
  moved_.assign(static_cast<std::size_t>(std::max(1, omp_get_max_threads())), 0);
}

// Velocity Verlet: half kick, drift (and free rotation for rigid bodies);
// walls move with their prescribed velocity.
template <bool Friction, bool Rigid>
[[gnu::noinline]] bool Simulation::first_half(Index k0, Index k1) {
  Bodies& b = s_.bodies;
  const Scalar dt = dt_, h = 0.5 * dt_;
  const Vec3 g = fx_.gravity ? s_.gravity : Vec3::Zero();
  const Vec3* BF = Rigid ? bf_.data() : sf_.data();
  const Vec3* BT = Rigid ? bt_.data() : st_.data();
  constexpr bool kRotate = Friction || Rigid;
  for (Index k = k0; k < k1; ++k) {
    if (b.kinematic[k]) {
      b.x[k] += dt * b.v[k];
      if constexpr (Rigid) pi_[k] = Vec3::Zero();  // turns by nothing below (q only renormalised)
      continue;
    }
    const Vec3 a = inv_mass_[k] * BF[k] + g;
    b.v[k] += h * a;
    b.x[k] += dt * b.v[k];
    // Velocities at the end of the step, predicted with the old forces
    // for the velocity-dependent forces (keeps damping second order), or
    // the half-step ones (set_predicted_velocities).
    vp_[k] = predict_ ? Vec3(b.v[k] + h * a) : b.v[k];
    if constexpr (Rigid) {
      // Angular momentum in the body frame after the half kick (rot_: the
      // rotation at the step's start).
      pi_[k] = b.inertia[k].cwiseProduct(rot_[k].transpose() * b.w[k]) + h * (rot_[k].transpose() * BT[k]);
    } else if constexpr (kRotate) {
      const Vec3 dw = (h * inv_inertia_[k][0]) * BT[k];
      b.w[k] += dw;
      wp_[k] = predict_ ? Vec3(b.w[k] + dw) : b.w[k];
    }
  }
  if constexpr (Rigid) {
    // The DLM split for all the range's bodies in one vectorised loop, then
    // the new rotation, angular velocity and sphere positions.
    rotate_free(b.q.data() + k0, pi_.data() + k0, inv_inertia_.data() + k0, k1 - k0, dt);
    for (Index k = k0; k < k1; ++k) {
      if (!b.kinematic[k]) {
        const Vec3& pi = pi_[k];
        rot_[k] = b.q[k].toRotationMatrix();
        b.w[k] = rot_[k] * pi.cwiseProduct(inv_inertia_[k]);
        wp_[k] = predict_
                     ? Vec3(rot_[k] * (pi + rot_[k].transpose() * (h * BT[k])).cwiseProduct(inv_inertia_[k]))
                     : b.w[k];
      }
      place_spheres(k);
    }
    return nl_.moved(s_.spheres.x, sphere_begin(k0), sphere_begin(k1));
  }
  return nl_.moved(b.x, k0, k1);
}

// Second half kick with the new forces.
template <bool Friction, bool Rigid>
void Simulation::second_half(Index k0, Index k1) {
  Bodies& b = s_.bodies;
  const Scalar h = 0.5 * dt_;
  const Vec3 g = fx_.gravity ? s_.gravity : Vec3::Zero();
  const Vec3* BF = Rigid ? bf_.data() : sf_.data();
  const Vec3* BT = Rigid ? bt_.data() : st_.data();
  for (Index k = k0; k < k1; ++k) {
    if (b.kinematic[k]) continue;
    b.v[k] += h * (inv_mass_[k] * BF[k] + g);
    if constexpr (Rigid) {
      Vec3 pi = b.inertia[k].cwiseProduct(rot_[k].transpose() * b.w[k]);
      pi += h * (rot_[k].transpose() * BT[k]);
      b.w[k] = rot_[k] * pi.cwiseProduct(inv_inertia_[k]);
    } else if constexpr (Friction) {
      b.w[k] += (h * inv_inertia_[k][0]) * BT[k];
    }
  }
}

// A run: the first step's first half, then segments of steps in one
// parallel region each, with a neighbour rebuild between two segments.
template <class K>
void Simulation::run_kernel(int64_t steps) {
  constexpr bool Friction = K::friction, Rigid = K::rigid;
  prepare_run<K>();
  if (steps > 0) {
    const double t0 = omp_get_wtime();
    // The work the walls do on the bed over the step (force at its start).
    if (guards_.interval > 0) wall_work_ -= dt_ * wall_power();
    bool rebuild = false;
#pragma omp parallel if (threaded()) reduction(|| : rebuild)
    {
      const auto [k0, k1] = thread_bodies();
      rebuild = first_half<Friction, Rigid>(k0, k1);
    }
    timers.integrate += omp_get_wtime() - t0;
    int64_t done = 0;
    std::exception_ptr error;
    interrupted_ = false;
    while (!error && done < steps && !interrupted_) {
      if (rebuild) rebuild_neighbors();
      rebuild = false;
      run_segment<K>(done, steps, rebuild, error);
    }
    if (error) std::rethrow_exception(error);
  }
  if constexpr (!Rigid) s_.spheres.x = s_.bodies.x;
}

// Two barriers a step: after the first halves (every position known) and
// after the pair loop (every pair force known); a guard step adds one more
// and a single. Each thread's sums and kicks touch its own bodies and
// spheres only.
template <class K>
void Simulation::run_segment(int64_t& done, int64_t steps, bool& rebuild, std::exception_ptr& error) {
  constexpr bool Friction = K::friction, Rigid = K::rigid;
  const typename K::Law& law = std::get<typename K::Law>(law_);
  const typename K::Law& wall_law = std::get<typename K::Law>(wall_law_);
  const auto pa = pair_arrays<typename K::Real>();
  const int64_t first = done, step_at_first = s_.step;
  const int64_t guard_every = guards_.interval;
  int* moved = moved_.data();
#pragma omp parallel if (threaded())
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const bool master = t == 0;  // keeps the step count, the timers and the wall work
    const auto [k0, k1] = thread_bodies();
    const auto [p0, p1] = thread_pairs(k0, k1);
    for (int64_t n = first; n < steps; ++n) {
      const double t0 = master ? omp_get_wtime() : 0;
      pair_forces<K>(pa, law, wall_law, dt_, static_cast<int32_t>(p0), static_cast<int32_t>(p1));
#pragma omp barrier
      sum_forces<Friction, Rigid, typename K::Real>(k0, k1);
      const double t1 = master ? omp_get_wtime() : 0;
      second_half<Friction, Rigid>(k0, k1);
      if (master) {
        ++s_.step;
        s_.time = t0_ + static_cast<Scalar>(s_.step - step0_) * dt_;  // no drift from summing dt
        timers.force += t1 - t0;
      }
      const int64_t step = step_at_first + (n - first) + 1;
      if (guard_every > 0 && step % guard_every == 0) {
#pragma omp barrier
#pragma omp single
        try {
          if constexpr (!Rigid) s_.spheres.x = s_.bodies.x;
          check_guards();
        } catch (...) {
          error = std::current_exception();
        }
        if (error) {
          if (master) done = n + 1;
          break;
        }
      }
      if (n + 1 == steps) {
        if (master) done = steps;
        if (master) timers.integrate += omp_get_wtime() - t1;
        break;
      }
      moved[t] = first_half<Friction, Rigid>(k0, k1);
      if (master && interrupt_) interrupted_ = interrupt_() != 0;
#pragma omp barrier
      if (master && guard_every > 0) wall_work_ -= dt_ * wall_power();
      if (master) timers.integrate += omp_get_wtime() - t1;
      bool any = false;
      for (int k = 0; k < nt; ++k) any = any || moved[k] != 0;
      if (any || interrupted_) {
        if (master) {
          done = n + 1;
          rebuild = any;
        }
        break;
      }
    }
  }
  keep_springs<typename K::Real>();  // (after an error too: the list holds the springs)
}

void Simulation::run(int64_t steps) {
  // One compiled kernel per law and enabled set of effects: nothing is paid
  // for an effect the scene does not use.
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        with_flags(
            [&](auto friction, auto damping, auto rigid, auto walls, auto mixed) {
              run_kernel<Kernel<Law, friction, damping, rigid, walls, mixed>>(steps);
            },
            fx_.friction, fx_.damping, rigid_, fx_.walls, mixed_);
      },
      law_);
}

std::vector<Contact> Simulation::contacts() const {
  std::vector<Contact> out;
  const auto& x = s_.spheres.x;
  const auto& r = s_.spheres.r;
  for (std::size_t i = 0; i + 1 < nl_.row.size(); ++i)
    for (int32_t p = nl_.row[i]; p < nl_.row[i + 1]; ++p) {
      const int32_t j = nl_.col[p];
      const Vec3 d = x[i] - x[j] - nl_.shift[p];
      const Scalar dist = d.norm();
      const Scalar xi = r[i] + r[j] - dist;
      const std::size_t np = forces_in_float_ ? po32_.f.size() : po_.f.size();
      if (xi <= 0 || p >= static_cast<int32_t>(np)) continue;
      const Vec3 n = d / dist;
      const Vec3 f = forces_in_float_ ? Vec3(po32_.f[p].cast<Scalar>()) : po_.f[p];
      out.push_back({static_cast<int32_t>(i), j, s_.spheres.body[i], s_.spheres.body[j],
                     x[i] - (r[i] - 0.5 * xi) * n, f, nl_.shift[p]});
    }
  return out;
}

Scalar Simulation::kinetic_energy() const {
  const Bodies& b = s_.bodies;
  Scalar e = 0;
  for (int32_t k : dynamic_) {
    e += 0.5 * b.mass[k] * b.v[k].squaredNorm();
    const Vec3 wb = b.q[k].conjugate() * b.w[k];
    e += 0.5 * wb.dot(b.inertia[k].cwiseProduct(wb));
  }
  return e;
}

Scalar Simulation::elastic_energy() const {
  Scalar e = 0;
  for (const Contact& c : contacts()) {
    const Scalar ri = s_.spheres.r[c.si], rj = s_.spheres.r[c.sj];
    const auto& kin = s_.bodies.kinematic;
    const bool wall = kin[s_.spheres.body[c.si]] || kin[s_.spheres.body[c.sj]];
    e += std::visit([&](const auto& law) { return law.energy(ri * rj / (ri + rj), overlap(s_, c)); },
                    wall ? wall_law_ : law_);
  }
  return e;
}

Scalar Simulation::potential_energy() const {
  Scalar e = 0;
  for (int32_t k : dynamic_) e -= s_.bodies.mass[k] * s_.gravity.dot(s_.bodies.x[k]);
  return e;
}

void Simulation::store_history() { s_.history = nl_.export_history(); }

Scalar Simulation::wall_power() const {
  const Bodies& b = s_.bodies;
  Scalar p = 0;
  const std::vector<Vec3>& f = body_forces();
  for (int32_t k : kinematic_) p += b.v[k].dot(f[k]);
  return p;
}

void Simulation::check_energy() {
  if (!energy_ref_ || dynamic_.empty()) return;
  const Scalar kinetic = kinetic_energy(), released = potential0_ - potential_energy();
  const Scalar gain = kinetic - kinetic0_ - released - wall_work_ - elastic0_;
  const Scalar in_play = kinetic + kinetic0_ + elastic0_ + std::abs(released) + std::abs(wall_work_);
  if (!(gain > guards_.max_energy_gain * in_play)) {
    // Passed: every kEnergyWindow checks the reference moves to now, so that
    // the tolerance (a fraction of the energies in play, wall work included)
    // does not grow with the length of the run.
    if (++energy_checks_ % kEnergyWindow == 0) {
      kinetic0_ = kinetic;
      potential0_ = potential_energy();
      elastic0_ = elastic_energy();
      wall_work_ = 0;
      energy_t0_ = s_.time;
    }
    return;
  }
  int32_t fastest = dynamic_[0];
  for (int32_t k : dynamic_)
    if (s_.bodies.v[k].squaredNorm() > s_.bodies.v[fastest].squaredNorm()) fastest = k;
  throw GuardError(
      fmt::format("guard: body {} at t = {:.4g} s: kinetic energy gained without a source: {:.4g} J now, "
                  "{:.4g} J more than the walls ({:.4g} J), gravity ({:.4g} J) and the stored elastic energy "
                  "({:.4g} J) supplied since t = {:.4g} s (limit {:.3g} of the {:.4g} J in play; the body is "
                  "the fastest, at {:.4g} m/s); likely cause: {}",
                  fastest, s_.time, kinetic, gain, wall_work_, released, elastic0_, energy_t0_,
                  guards_.max_energy_gain, in_play, s_.bodies.v[fastest].norm(), kStepCause));
}

void Simulation::check_guards() {
  const Bodies& b = s_.bodies;
  auto fmt_g = [](Scalar v) { return fmt::format("{:.4g}", v); };
  auto fault = [&](int32_t body, const std::string& what, const std::string& cause) {
    throw GuardError("guard: body " + std::to_string(body) + " at t = " + fmt_g(s_.time) + " s: " + what +
                     "; likely cause: " + cause);
  };
  const std::string step_cause = kStepCause;
  for (int32_t k : dynamic_) {
    if (!b.x[k].allFinite() || !b.v[k].allFinite() || !b.w[k].allFinite())
      fault(k, "NaN or Inf in its position or velocity", step_cause);
    const Scalar speed = b.v[k].norm();
    if (speed > guards_.max_speed)
      fault(k, "speed " + fmt_g(speed) + " m/s above the limit " + fmt_g(guards_.max_speed) + " m/s",
            step_cause);
    for (int a = 0; a < 3; ++a)
      if (!s_.domain.periodic[a] && (b.x[k][a] < guards_.lo[a] || b.x[k][a] > guards_.hi[a]))
        fault(k,
              std::string("centre ") + "xyz"[a] + " = " + fmt_g(b.x[k][a]) + " m outside the cell [" +
                  fmt_g(guards_.lo[a]) + ", " + fmt_g(guards_.hi[a]) + "] m",
              "it passed through a wall: " + step_cause);
  }
  for (int32_t k : dynamic_)
    if (!body_forces()[k].allFinite()) fault(k, "NaN or Inf in a contact force", step_cause);
  const auto& x = s_.spheres.x;
  const auto& r = s_.spheres.r;
  for (std::size_t i = 0; i + 1 < nl_.row.size(); ++i)
    for (int32_t p = nl_.row[i]; p < nl_.row[i + 1]; ++p) {
      const int32_t j = nl_.col[p];
      const Scalar xi = r[i] + r[j] - (x[i] - x[j] - nl_.shift[p]).norm();
      const Scalar rel = xi / std::min(r[i], r[j]);
      if (rel > guards_.max_overlap)
        fault(s_.spheres.body[i],
              "overlap " + fmt_g(rel) + " of the smaller radius with body " +
                  std::to_string(s_.spheres.body[j]) + " (limit " + fmt_g(guards_.max_overlap) + ")",
              "the contact is too soft for the load (material.youngs) or the step too large (run.dt)");
    }
  check_energy();
}

}  // namespace lsc
