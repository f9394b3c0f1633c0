// The DEM engine: velocity-Verlet time stepping of bodies made of spheres,
// with a contact law (contact_law.hpp: Hertz-Mindlin or a linear
// spring-dashpot), a Verlet neighbour list and kinematic walls.
// The steps between two neighbour builds run in one parallel region with
// two barriers a step; each thread owns a range of bodies (and their
// spheres) for the sums and kicks, and a range of pairs for the contacts.
// The law and the enabled effects select one compiled kernel; a scene
// without friction, damping or rigid bodies runs a kernel without that code.
#pragma once
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <variant>
#include <vector>

#include "libcommon/engine/contact_law.hpp"
#include "libcommon/engine/material.hpp"
#include "libcommon/engine/neighbor.hpp"
#include "libcommon/engine/state.hpp"

namespace lsc {

// The effects a state calls for, derived from what the engine integrates
// and nothing else: friction when its material has mu > 0, damping when
// A_n > 0 (linear law: e < 1), gravity when its gravity vector is non-zero. Rigid multi-sphere
// bodies (and so rotation of orientations) are enabled when the state holds
// a body of more than one sphere; sphere rotation (angular velocity only)
// comes with friction. The walls' own contact constants are looked up pair
// by pair only when their material differs from the particles'
// (walls_differ); friction and damping are on when either material has them.
struct Effects {
  bool friction = true;  // Mindlin tangential force with history, Coulomb cap
  bool damping = true;   // BSHP normal damping (linear law: the dashpot)
  bool gravity = true;
  bool walls = false;  // the walls' material differs from the particles'
};
Effects effects_of(const State& s);

// Checks of a run that stop it, with a GuardError, before a broken state is
// integrated further: every `interval` steps (0 = never), NaN/Inf in the
// positions, velocities, angular velocities and forces of the dynamic
// bodies, an overlap above `max_overlap` of the smaller radius, a speed
// above `max_speed`, a centre outside [lo, hi] on the axes that are not
// periodic, and kinetic energy gained without a source: since a reference
// (the first guarded run(), then every 10 passed checks), E_kin + E_grav may
// grow by at most the work of the walls and the elastic energy stored at the
// reference (the rest goes to the contacts and to dissipation); a gain above
// that by more than `max_energy_gain` times the energies in play (E_kin then
// and now, the stored energy, the gravitational energy released, the wall
// work) is a fault. (The Mindlin springs' stored energy is left out: small
// beside the Hertz energy, and within the tolerance.)
struct Guards {
  int interval = 0;
  Scalar max_overlap = kMaxOverlapFraction;
  Scalar max_energy_gain = 0.1;
  Scalar max_speed = std::numeric_limits<Scalar>::infinity();  // [m/s]
  Vec3 lo = Vec3::Constant(-std::numeric_limits<Scalar>::infinity());
  Vec3 hi = Vec3::Constant(std::numeric_limits<Scalar>::infinity());
};

// A guard stopped the run; the message names the body, the time, the
// quantity and the likely cause.
struct GuardError : Error {
  using Error::Error;
};

template <class T>
struct PairArrays;  // the pair loop's arrays (simulation.cpp), its outputs of type T

// Wall seconds by part of the step, as the first thread sees them (a wait
// at a barrier counts to the part before it).
struct StepTimers {
  double neighbor = 0, force = 0, integrate = 0;
};

class Simulation {
 public:
  using Index = std::ptrdiff_t;

  // The kernel is chosen by effects_of(state) (material and gravity of the state).
  Simulation(State& state, Scalar dt, Scalar skin);

  // Advances `steps` time steps; state.spheres.x is current on return.
  // With an interrupt set, a run returns early (interrupted() true) at the
  // first step end after interrupt() returned non-zero (the thread that
  // keeps the step count asks it once a step), the state half a step on:
  // for a clean stop (a signal), not to be continued.
  void run(int64_t steps);
  void set_interrupt(int (*interrupt)()) { interrupt_ = interrupt; }
  bool interrupted() const { return interrupted_; }

  State& state() { return s_; }
  const State& state() const { return s_; }
  Scalar dt() const { return dt_; }
  const Effects& effects() const { return fx_; }
  bool rigid() const { return rigid_; }
  const NeighborList& neighbors() const { return nl_; }

  // Touching pairs with their last computed forces.
  std::vector<Contact> contacts() const;
  // Translational + rotational kinetic energy of the dynamic bodies [J].
  Scalar kinetic_energy() const;
  // Elastic energy stored in the contacts by the law's normal spring, e.g.
  // sum of 2/5 k xi^(5/2) for Hertz [J].
  Scalar elastic_energy() const;
  // Gravitational potential energy of the dynamic bodies, -m g.x [J].
  Scalar potential_energy() const;
  // Net contact force on each sphere from the last evaluation (summed on
  // demand: the step sums per body; zero before the first).
  std::vector<Vec3> sphere_forces() const;
  // Net contact force and torque (about the centre of mass) on each body
  // from the last evaluation: what the kicks use.
  const std::vector<Vec3>& body_forces() const { return rigid_ ? bf_ : sf_; }
  const std::vector<Vec3>& body_torques() const { return rigid_ ? bt_ : st_; }
  // Copies the live Mindlin springs into state().history (for output).
  void store_history();

  // Velocities the velocity-dependent forces (damping, the tangential
  // spring's increment) see at the end of a step: predicted with the old
  // forces, v(n+1/2) + dt/2 a(n) (true, the default), or the half-step
  // velocity v(n+1/2) itself (false; what LAMMPS and LIGGGHTS use).
  void set_predicted_velocities(bool on) { predict_ = on; }
  // The pair loop in float (run.precision = "mixed"): each pair's geometry
  // (relative to the pair, from positions in double), forces, torques and
  // Mindlin springs in float (the list keeps the springs, float-rounded);
  // positions, velocities and every sum stay double. Off (double
  // throughout) by default.
  void set_mixed_precision(bool on) { mixed_ = on; }

  // Run guards (checked inside run()); off by default.
  void set_guards(const Guards& g) { guards_ = g; }
  // Runs the guards now; throws GuardError on the first fault.
  void check_guards();

  StepTimers timers;

 private:
  // K: a Kernel<Law, Friction, Damping, Rigid> (simulation.cpp).
  template <class K>
  void prepare_run();
  template <class K>
  void run_kernel(int64_t steps);
  // Steps from `done` on, whose first half (kick, drift) is done, in one
  // parallel region; returns after the last step, a failed guard (`error`),
  // or a first half after which the neighbour list must be rebuilt.
  template <class K>
  void run_segment(int64_t& done, int64_t steps, bool& rebuild, std::exception_ptr& error);
  template <class K>
  void compute_forces();
  // The parts of a step on the bodies [k0, k1) of one thread (their spheres
  // are first[k0] .. first[k1] - 1): the first half kick and drift, true
  // where a sphere moved more than half the skin since the last build; the
  // net force and torque of the bodies (sphere scenes: of their spheres); the
  // second half kick.
  template <bool Friction, bool Rigid>
  bool first_half(Index k0, Index k1);
  template <bool Friction, bool Rigid, class T>
  void sum_forces(Index k0, Index k1);
  template <bool Friction, bool Rigid>
  void second_half(Index k0, Index k1);
  // The bodies [k0, k1) of the calling thread in a parallel region: one
  // contiguous range per thread with about equal work (body_cost_).
  std::pair<Index, Index> thread_bodies() const;
  std::pair<Index, Index> thread_pairs(Index k0, Index k1) const;
  Index sphere_begin(Index k) const;
  bool threaded() const;  // enough spheres for the step's loops to run on all threads
  // The pair loop's arrays, its outputs (of type T) sized to the list.
  template <class T>
  PairArrays<T> pair_arrays();
  template <class T>
  struct PairOutputs {
    std::vector<V3<T>> f, ti, tj;  // per pair: force on i, torques on i and j about their centres
  };
  template <class T>
  PairOutputs<T>& pair_outputs();  // po_ or po32_
  template <class T>
  std::vector<Vec3> sphere_forces(const PairOutputs<T>& o) const;
  // The float kernel's springs (spring32_, copied from the list by
  // pair_arrays) back into the list, which keeps them across rebuilds.
  template <class T>
  void keep_springs();
  void rebuild_neighbors();
  void wrap_bodies();
  // Rigid scenes: sphere x and v of body k from the body and rot_.
  void place_spheres(Index k);
  // All bodies' spheres (first recomputing rot_ from q when `rotations`;
  // walls never turn, dynamic bodies' rot_ is set by the kick that turns them).
  void update_sphere_kinematics(bool rotations);

  State& s_;
  Scalar dt_;
  int (*interrupt_)() = nullptr;
  bool interrupted_ = false;  // set by the first thread before a barrier, read by all after it
  Effects fx_;
  // The contact law of the state's materials, taken at construction: of the
  // particles' pairs, and of a particle on a wall sphere.
  using LawVariant = std::variant<HertzMindlin, LinearSpringDashpot>;
  static LawVariant make_law(const Material& a, const Material& b);
  LawVariant law_, wall_law_;
  bool mixed_ = false;
  bool rigid_;
  NeighborList nl_;
  std::vector<int32_t> dynamic_, kinematic_;
  // The pair loop's outputs; in float in the mixed kernel (half the bytes
  // the loop writes and the sums read).
  PairOutputs<Scalar> po_;
  PairOutputs<float> po32_;
  std::vector<V3<float>> spring32_;
  bool forces_in_float_ = false;  // the last pair loop wrote po32_
  // Per body: 1 / mass and 1 / principal moments of inertia, taken at
  // construction like the material (a changed mass needs a new Simulation).
  std::vector<Scalar> inv_mass_;
  std::vector<Vec3> inv_inertia_;
  // Per body: velocity and angular velocity predicted for the step's end.
  std::vector<Vec3> vp_, wp_;
  // Per sphere: velocity (rigid scenes); force and torque (sphere scenes,
  // where they are the bodies').
  std::vector<Vec3> sv_, sf_, st_;
  // Per body: force and torque (rigid scenes, walls included).
  std::vector<Vec3> bf_, bt_;
  // Per body: rotation matrix of q, body -> world (rigid scenes): set at
  // construction, at the start of each run and where the kick turns a body.
  std::vector<Mat3> rot_;
  std::vector<Vec3> pi_;  // rigid: body-frame angular momentum within a first half
  // Cumulative work per body (its spheres' listed pairs, its spheres and
  // kick), set at each neighbour build: body_cost_[k] is that of bodies < k.
  std::vector<int64_t> body_cost_;
  std::vector<int> moved_;    // per thread: its first half needs a rebuild
  Scalar wall_power() const;  // power of the contact forces on the walls, sum v . F [W]
  void check_energy();

  Guards guards_;
  // Energy guard: energies at the first guarded run(), wall work since then.
  bool energy_ref_ = false;
  Scalar kinetic0_ = 0, potential0_ = 0, elastic0_ = 0, wall_work_ = 0, energy_t0_ = 0;
  int64_t energy_checks_ = 0;
  static constexpr int kEnergyWindow = 10;  // checks between moves of the reference
  bool forces_valid_ = false;
  bool predict_ = true;
  Scalar t0_ = 0;  // time and step at construction
  int64_t step0_ = 0;
};

}  // namespace lsc
