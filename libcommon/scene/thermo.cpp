#include "libcommon/scene/thermo.hpp"

#include <fmt/core.h>
#include <omp.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "libcommon/base/progress.hpp"
#include "libcommon/engine/validation.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/steady.hpp"

namespace lsc {

ThermoRow thermo_row(const Simulation& sim, const SceneConfig& c, Scalar v0) {
  const State& s = sim.state();
  ThermoRow r;
  r.time = s.time;
  r.strain = v0 * s.time / c.wall_diameter;
  r.kinetic_energy = sim.kinetic_energy();
  std::size_t particles = 0;
  for (std::size_t b = 0; b < s.num_bodies(); ++b) particles += !s.bodies.kinematic[b];
  const std::vector<Contact> cs = sim.contacts();
  r.contacts_per_particle = particles ? Scalar(cs.size()) / Scalar(particles) : 0;
  for (const Contact& k : cs) {
    const Scalar rel = overlap(s, k) / (2 * std::min(s.spheres.r[k.si], s.spheres.r[k.sj]));
    r.mean_overlap += rel;
    r.max_overlap = std::max(r.max_overlap, rel);
  }
  if (!cs.empty()) r.mean_overlap /= Scalar(cs.size());
  const WallForces w = wall_forces(s, sim.sphere_forces());
  r.wall_shear = wall_shear_force(w.lower, w.upper);
  r.wall_normal = -(w.lower.z() + w.upper.z());
  return r;
}

std::string run_header(const std::string& program, const std::string& output, const SceneConfig& c,
                       const State& s, Scalar dt, const TimeStepPlan& plan, Scalar t_end) {
  std::size_t particles = 0, particle_spheres = 0;
  for (std::size_t b = 0; b < s.num_bodies(); ++b)
    if (!s.bodies.kinematic[b]) {
      ++particles;
      particle_spheres += std::size_t(s.bodies.count[b]);
    }
  const Material& m = c.material;
  std::string law = m.law == ContactLaw::hertz_mindlin
                        ? fmt::format("E = {:g} Pa, A_n = {:g} s", m.youngs, m.damping)
                        : fmt::format("linear law, k_n = {:g} N/m, e = {:g}", m.stiffness, m.restitution);
  if (const Material w = c.walls(); walls_differ(m, w))
    law += m.law == ContactLaw::hertz_mindlin
               ? fmt::format(" (walls: E = {:g} Pa, nu = {:g}, A_n = {:g} s, mu = {:g})", w.youngs, w.poisson,
                             w.damping, w.friction)
               : fmt::format(" (walls: k_n = {:g} N/m, e = {:g}, mu = {:g})", w.stiffness, w.restitution,
                             w.friction);
  if (c.precision == "mixed") law += ", the pair loop in float (run.precision = \"mixed\")";
  const std::string rule = c.dt > 0 ? "run.dt" : fmt::format("{:g} steps per contact", steps_per_contact(c));
  return fmt::format(
      "{} {}: {} of {}, {} particles ({} spheres), {} wall spheres, mu = {:g}, {}, "
      "dt = {:.4g} s (bound {:.4g} s; {}), {} threads, t = {:g} -> {:g} s",
      program, output, c.shape, c.aspect_ratio, particles, particle_spheres,
      s.num_spheres() - particle_spheres, m.friction, law, dt, plan.bound.bound.dt, rule,
      omp_get_max_threads(), s.time, t_end);
}

std::string step_accuracy_line(const SceneConfig& c, Scalar dt, const StepRadii& radii) {
  CollisionSetup pair;
  pair.radius = radii.smallest;
  pair.material = c.material;
  pair.speed = c.step_rule.reference_speed;
  pair.predicted_velocities = c.damping_velocity == "predicted";
  pair.mixed_precision = c.precision == "mixed";
  // The impact at dt against dt/16: steps in contact, restitution, contact
  // time; or why it was not measured.
  auto measure = [&](const CollisionSetup& setup) {
    try {
      CollisionSetup at = setup, fine = setup;
      at.dt = dt;
      fine.dt = dt / 16;
      const CollisionResult a = simulate_collision(at), f = simulate_collision(fine);
      return fmt::format(
          "takes {} steps; restitution {:.4f} ({:+.2f} % against dt/16), contact time {:.4g} s ({:+.2f} %)",
          a.steps, a.restitution, 100 * (a.restitution / f.restitution - 1), a.contact_time,
          100 * (a.contact_time / f.contact_time - 1));
    } catch (const std::exception& e) {
      return std::string("not measured (") + e.what() + ")";
    }
  };
  std::string line = fmt::format("# step accuracy: an impact of the smallest spheres at {:g} m/s {}",
                                 pair.speed, measure(pair));
  // Walls whose normal law differs (not friction alone, which a head-on
  // impact does not feel) have their own contact time and bound.
  Material w = c.walls();
  w.friction = c.material.friction;
  if (walls_differ(c.material, w)) {
    CollisionSetup on_wall = pair;
    on_wall.wall = w;
    on_wall.wall_radius = radii.wall;
    line += "; on a wall sphere it " + measure(on_wall);
  }
  return line;
}

std::string thermo_header() {
  return fmt::format("{:>10} {:>9} {:>11} {:>10} {:>10} {:>10} {:>11} {:>11} {:>9}", "time[s]", "strain",
                     "E_kin[J]", "contacts/N", "ovl/d", "ovl/d_max", "F_shear[N]", "F_normal[N]", "steps/s");
}

std::string thermo_line(const ThermoRow& r, double steps_per_s) {
  return fmt::format(
      "{:>10.7g} {:>9.3f} {:>11.4e} {:>10.3f} {:>10.3e} {:>10.3e} {:>11.4e} {:>11.4e} {:>9.3g}", r.time,
      r.strain, r.kinetic_energy, r.contacts_per_particle, r.mean_overlap, r.max_overlap, r.wall_shear,
      r.wall_normal, steps_per_s);
}

std::string log_path(const std::string& output) {
  return output + (std::filesystem::exists(output) ? ".log.partial" : ".log");
}

void publish_log(const std::string& output) {
  std::error_code ec;
  if (std::filesystem::exists(output + ".log.partial", ec))
    std::filesystem::rename(output + ".log.partial", output + ".log", ec);
  if (ec) throw Error(output + ".log: cannot replace it with the new run's log (" + ec.message() + ")");
}

ThermoLog::ThermoLog(const std::string& output, bool append, bool echo)
    : path_(log_path(output)), label_(short_name(output)), echo_(echo) {
  std::error_code ec;
  if (!append && path_ == output + ".log") std::filesystem::remove(output + ".log.partial", ec);  // stale
  f_ = std::fopen(path_.c_str(), append ? "a" : "w");
  if (!f_) throw Error(path_ + ": cannot write the log (" + std::strerror(errno) + ")");
}

ThermoLog::~ThermoLog() {
  if (f_) std::fclose(f_);
}

void ThermoLog::line(const std::string& text) {
  if (std::fprintf(f_, "%s\n", text.c_str()) < 0 || std::fflush(f_) != 0)
    throw Error(path_ + ": cannot write the log (" + std::strerror(errno) + ")");
  if (echo_) {
    // On a terminal, first clear the progress line that Progress redraws.
    std::fprintf(stderr, "%s%s| %s\n", isatty(STDERR_FILENO) ? "\r\033[K" : "", label_.c_str(), text.c_str());
    std::fflush(stderr);
  }
}

}  // namespace lsc
