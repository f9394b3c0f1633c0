// The thermo log of the fill and the shear: a LAMMPS-style line every
// run.thermo_interval of simulated time, to <output>.log and (unless quiet)
// to the terminal, after header lines that state the run.
#pragma once
#include <cstdio>
#include <string>

#include "libcommon/engine/simulation.hpp"
#include "libcommon/scene/config.hpp"

namespace lsc {

struct ThermoRow {
  Scalar time = 0;            // [s]
  Scalar strain = 0;          // wall travel V0 t / d_p (d_p = cell.wall_diameter)
  Scalar kinetic_energy = 0;  // [J]
  Scalar contacts_per_particle = 0;
  Scalar mean_overlap = 0, max_overlap = 0;  // overlap / diameter of the smaller sphere
  Scalar wall_shear = 0;                     // force of the walls on the bed along their motion [N]
  Scalar wall_normal = 0;                    // downward force of the bed on the walls (-z) [N]
};

// The row of the current state of `sim` (forces from its last evaluation);
// the walls move at relative speed v0 (0 in the fill).
ThermoRow thermo_row(const Simulation& sim, const SceneConfig& c, Scalar v0);

// The first line of a log: program, output, the scene's particles and
// material, the step `dt` and the bound of its plan (plan_time_step),
// threads, the time span (to t_end).
std::string run_header(const std::string& program, const std::string& output, const SceneConfig& c,
                       const State& s, Scalar dt, const TimeStepPlan& plan, Scalar t_end);

// The second line of a log: what the step `dt` costs in accuracy, measured
// on a head-on impact of two spheres of `radius` (the state's smallest,
// step_radii) at
// run.reference_speed (lsc-validate's collision, through the engine):
// steps in contact, and the restitution and contact time against the same
// impact at dt / 16; where the walls' normal law differs, also for one such
// sphere on a wall sphere of radii.wall.
std::string step_accuracy_line(const SceneConfig& c, Scalar dt, const StepRadii& radii);

// The column names (with units) and one formatted row.
std::string thermo_header();
std::string thermo_line(const ThermoRow& r, double steps_per_s);

// The log of a run that writes `output`: <output>.log, or, while a
// finished <output> exists (a rerun over it), <output>.log.partial until
// the new output replaces the old one (publish_log), so that the log beside
// a file is always the log of the run that made it.
std::string log_path(const std::string& output);
// After <output> was committed: its run's <output>.log.partial, if any,
// becomes <output>.log.
void publish_log(const std::string& output);

// Appends lines to the log of `output` (log_path; created, or appended to on
// a resume) and echoes them to stderr unless quiet, after "<short output>| "
// (short_name: case/seed/file) so that the lines of parallel runs (make -j)
// can be told apart; each line is flushed.
class ThermoLog {
 public:
  ThermoLog(const std::string& output, bool append, bool echo);
  ~ThermoLog();
  ThermoLog(const ThermoLog&) = delete;
  ThermoLog& operator=(const ThermoLog&) = delete;
  void line(const std::string& text);

 private:
  std::string path_, label_;
  std::FILE* f_ = nullptr;
  bool echo_;
};

}  // namespace lsc
