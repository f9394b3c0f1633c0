// The work of the fill and shear stages, callable from the programs and
// the tests. File handling (atomic outputs, checkpoints) lives here too, so
// that each program only parses flags.
#pragma once
#include <functional>
#include <string>

#include "libcommon/engine/simulation.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/steady.hpp"

namespace lsc {

// The Verlet skin of the scene: run.skin times the mean constituent-sphere
// diameter of the particles.
Scalar scene_skin(const SceneConfig& c, const State& s);

struct FillResult {
  State state;
  Scalar settle_time = 0;    // simulated time until the criterion held [s]
  Scalar kinetic_ratio = 0;  // E_kin / (N m g <d>) at the end
};

// Builds the cell, places the particles and lets them settle under gravity
// until E_kin < fill_kinetic_tolerance * N <m> g <d> (after fill_min_time,
// checked every fill_check_interval); throws when fill_max_time passes first.
// With the output's name, a thermo log (thermo.hpp) goes to <output>.log.
FillResult fill_cell(const SceneConfig& c, const std::vector<Scalar>& diameters, bool progress,
                     const std::string& output = "");

struct ShearOptions {
  std::string output;   // sheared.h5
  bool resume = false;  // continue from the last complete checkpoint
  bool finish = false;  // with resume: end at the last checkpoint instead of running on
  bool fresh = false;   // remove the checkpoints of an earlier run (without it they are refused)
  std::string extend;   // a previous sheared.h5 to continue, merged into the output (optional)
  // The initial state is a sheared file's final state (this file): its
  // clock continues, the output holds this run only (a new stage, e.g. at
  // another mu or V0). Settings fixed by the fill stay refused.
  std::string continues;
  std::string command_line;
  bool progress = true;
  // With shear.stop_steady_strain: more series for the stop rule to watch
  // besides the per-step ones (lsc-shear: the A/B series of the analysis
  // part, analysis/shear_monitor.hpp). Called at each checkpoint with the
  // snapshot files of the run so far, in order; adds its series to `s`.
  std::function<void(const std::vector<std::string>& files, SteadyState& s)> watch;
};

// Settings an extension (--extend) may change: none that changes the
// physics already run (the step follows a new output interval).
inline const std::vector<std::string> kExtensionMayChange{"shear.end_time",
                                                          "shear.stop_steady_strain",
                                                          "shear.min_strain_before_window",
                                                          "shear.output_interval",
                                                          "shear.series_interval",
                                                          "shear.checkpoint_interval",
                                                          "run.threads",
                                                          "run.thermo_interval",
                                                          "coarsegrain.",
                                                          "profiles."};

// Shears `initial` (time reset to 0 unless extending or continuing) to c.end_time, with
// the scene's material and gravity applied to it (apply_physics). The run
// is cut into checkpoint segments written to <output>.partial/; each segment
// restarts the engine from the stored state, so a resumed run equals an
// uninterrupted one bit for bit. At the end the segments are merged into
// <output> (atomic rename) and the partial folder is removed. A resume whose
// settings differ from the checkpoints' (other than run.threads), and an
// extension that changes anything but shear.end_time and run.threads, are
// refused (UsageError naming the settings). With `finish` (and resume) the
// run ends at its last checkpoint (shear_settings_used).
void shear_cell(const State& initial, const SceneConfig& c, const ShearOptions& o);

// The settings a shear's output records, at time t. Stopped by the rule
// (`stopped`): t as shear.end_time and, as coarsegrain.window, the last
// stop_steady_strain of the run. Finished early (`finish`, t < end time):
// t as the end time; with the stop rule the same window but never before
// the steady state; without it the scene's window cut at t (UsageError if
// it starts after t). Otherwise c. Says on stderr what it chose.
SceneConfig shear_settings_used(const SceneConfig& c, const SteadyState& steady, Scalar t, bool stopped,
                                bool finish);

// The start of the stop rule's window for a run that ends at t_end: the
// last shear.stop_steady_strain d_p of wall travel, never before the
// steady state (steady_from; NaN: unknown).
Scalar stop_rule_window_begin(const SceneConfig& c, Scalar t_end, Scalar steady_from);

}  // namespace lsc
