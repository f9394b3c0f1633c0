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
// material, the step and its bound, threads, the time span (to t_end).
std::string run_header(const std::string& program, const std::string& output, const SceneConfig& c,
                       const State& s, Scalar dt, Scalar t_end);

// The column names (with units) and one formatted row.
std::string thermo_header();
std::string thermo_line(const ThermoRow& r, double steps_per_s);

// Appends lines to a log file (created, or appended to on a resume) and
// echoes them to stderr unless quiet, after "<label>| " so that the lines of
// parallel runs (make -j) can be told apart; each line is flushed.
class ThermoLog {
 public:
  ThermoLog(const std::string& path, bool append, bool echo, std::string label);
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
