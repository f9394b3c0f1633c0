// The scene configuration (pipelines/lsc.toml): one struct with the SPEC's
// defaults, read from TOML text, overridable value by value, and written
// back as TOML into every output file.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "libcommon/engine/material.hpp"
#include "libcommon/engine/particle_template.hpp"

namespace lsc {

struct SceneConfig {
  // [cell]
  Scalar wall_diameter = 8.55e-3;
  Vec3 size{25, 25, 20};  // in wall diameters
  Scalar shear_speed = 0.038;
  // The lattice of the bottom halves' wall spheres (make_cell): "square" or
  // "triangular" (the default: on the square lattice rod spheres sink into
  // the pockets at the split and are pinched, docs/reliability.md). Files
  // written before the setting existed used "square" (parse_stored_config).
  std::string wall_lattice = "triangular";
  // Spheres per lattice spacing along x in the two bottom rows beside the
  // split (make_cell): 1 keeps the lattice; more make those rows nearly
  // smooth ridges along x, so that the pockets between the two walls hardly
  // close as they slide and stay steeper than the friction angle
  // (docs/reliability.md); the default 3. Files written before the setting
  // existed used 1 (parse_stored_config).
  int split_row_density = 3;
  // [particles]
  int count = 4500;
  Scalar mean_diameter = 7.6e-3;
  Scalar spread = 0.2;
  // The shape (particle_template: "chain" of aspect_ratio spheres, or
  // "sphere"); particle() builds it.
  std::string shape = "chain";
  int aspect_ratio = 1;
  int64_t seed = 1;
  // [material]: the particles' (and the walls' unless [wall_material] says otherwise)
  Material material;
  // [wall_material]: the keys (material_keys() with `wall`: not the law or
  // the density) in which the walls' spheres differ from [material]; every
  // other key is the particles'. walls() is the walls' material.
  std::map<std::string, Scalar> wall_material;
  Material walls() const;
  // [run]
  Scalar gravity = 9.81;
  Scalar dt = 0;
  // run.reference_speed and run.steps_per_contact; steps_per_contact = 0
  // (the default) takes the shape's (steps_per_contact() below).
  TimeStepRule step_rule{1.0, 0.0};
  // Velocities the damping and friction forces see at a step's end:
  // "predicted" or "half_step" (Simulation::set_predicted_velocities).
  std::string damping_velocity = "predicted";
  // The pair loop's arithmetic: "double", or "mixed" (each pair's geometry,
  // forces and springs in float, positions and sums in double:
  // Simulation::set_mixed_precision; docs/performance.md measures it).
  std::string precision = "mixed";
  Scalar skin = 0.2;
  int threads = 0;
  Scalar thermo_interval = 0.1;  // simulated time between lines of the thermo log [s]
  // The largest overlap the scene accepts, a fraction of the smaller radius
  // of a pair: the run guards stop a fill or shear beyond it, and the
  // time-step bound (scene_step_bound) is evaluated at it, so that a run
  // within it is stable by the bound. At most kMaxOverlapFraction (0.5,
  // which files written before the setting existed had: parse_stored_config).
  // The default, a quarter radius, is twice the largest overlap the SPEC
  // and shape studies' fills and shears reached on the triangular wall with
  // dense rows beside the split (0.11 of a radius); the square lattice at
  // the split pinches rods to 0.47 of a radius in transients (both:
  // docs/reliability.md).
  Scalar max_overlap = 0.25;
  // [fill]
  Scalar fill_max_time = 5.0, fill_min_time = 0.2, fill_kinetic_tolerance = 1e-5, fill_check_interval = 0.01;
  // [shear]
  Scalar end_time = 500, output_interval = 1.0, series_interval = 0.01, checkpoint_interval = 10;
  // Stop before end_time once the monitored series have been stationary for
  // this strain V0 (t - t_steady) / d_p [d_p]; 0 = run to end_time.
  Scalar stop_steady_strain = 0;
  // The strain V0 t / d_p the shear must reach before its averaging window
  // starts [d_p] (the paper: ~280 for a stable band): the stop rule waits
  // for it, and a fixed window that starts earlier is refused. 0: none.
  Scalar min_strain_before_window = 0;
  // [coarsegrain]
  Scalar cg_cell_size = 0;
  // How a sphere and a branch vector are shared among the cells: "exact"
  // (overlap volumes and lengths, SPEC §3), "centre" (all to the cell of the
  // centre) or "lucy" (a 2-D Lucy kernel of radius cg_kernel_radius in y-z,
  // sampled at the cell centres; 0: the mean diameter).
  std::string cg_method = "exact";
  Scalar cg_kernel_radius = 0;
  // The branch vector of a contact's stress: "body" (from the particle's
  // centre of mass: the Cauchy stress of rigid bodies, their internal
  // constraint forces included) or "sphere" (from the constituent sphere's
  // centre, as a sphere-based coarse-graining of multi-sphere particles
  // does: the internal forces left out). Same for spheres.
  std::string cg_branch = "body";
  // The averaging window [window_begin, window_end] [s], or (TOML
  // window = "run", window_from_run) the window the run itself gives
  // (analysis/coarsegrain.hpp: run_window), resolved by coarse-graining into
  // the numbers its output records.
  Scalar window_begin = 400, window_end = 500;
  bool window_from_run = false;
  // [profiles]
  Scalar position_a = 0, position_b = 0.08;  // A at y_a, B at -+y_b [m]
  Scalar column_width = 0.01;                // width of the A and B columns [m] (docs/statistics.md)
  // The wide B: columns over wide_b_inner < |y| < wide_b_outer on both sides
  // [m], all of the bulk outside the band (docs/statistics.md §2).
  Scalar wide_b_inner = 0.06, wide_b_outer = 0.095;

  Vec3 cell_length() const { return size * wall_diameter; }
  // Checks every value, (relations) the settings that depend on each other
  // (check_relations) and (step_bound) that the time step, or the default
  // rule's, lies within scene_step_bound; throws UsageError naming the key.
  void validate(bool step_bound = true, bool relations = true) const;
  // The particles' template (particles.shape, particles.aspect_ratio).
  ParticleTemplate particle() const { return particle_template(shape, aspect_ratio); }
  std::string to_toml() const;
};

// The radii that set a scene's time step and its bound: its smallest and
// largest particle spheres and its largest wall sphere. step_radii(c): from
// the settings, the extremes a generated particle can have (before a state
// exists: the check of a scene); step_radii(c, s) (shear_cell.hpp): a
// state's own.
struct StepRadii {
  Scalar smallest, largest, wall;
};
StepRadii step_radii(const SceneConfig& c);

// The time-step bound at radii r: step_bound (material.hpp, the law's) at
// run.max_overlap of the smaller radius, over the smallest and largest
// particle spheres, with each other and the smallest with a wall sphere;
// the masses are those of one constituent sphere (a rod's effective mass at
// a contact is larger, so the bound is conservative). `pair` names the
// limiting pair.
struct SceneStepBound {
  StepBound bound;
  std::string pair;
  Scalar max_overlap;            // the overlap it holds up to, a fraction of the smaller radius
  std::string describe() const;  // "<dt> s (<pair>, limited by ...)"
};
SceneStepBound scene_step_bound(const SceneConfig& c, const StepRadii& r);
inline SceneStepBound scene_step_bound(const SceneConfig& c) { return scene_step_bound(c, step_radii(c)); }

// The time step, planned in this one place: run.dt, or with 0 the default
// rule (the law's contact time at run.reference_speed of the smallest
// particle sphere on another, default_time_step, or on a wall sphere of the
// walls' material, whichever is shorter, over run.steps_per_contact), with the
// bound at the same radii; throws UsageError naming the setting when the
// step exceeds the bound.
struct TimeStepPlan {
  Scalar dt;
  SceneStepBound bound;
  StepRadii radii;
};
TimeStepPlan plan_time_step(const SceneConfig& c, const StepRadii& r);
// plan_time_step at the settings' radii (a scene's check before any state).
inline void check_step_bound(const SceneConfig& c) { (void)plan_time_step(c, step_radii(c)); }
// Throws UsageError when settings disagree with each other: a fixed window
// before shear.min_strain_before_window, a stop rule's window of fewer than
// 4 output intervals.
void check_relations(const SceneConfig& c);
// Throws UsageError when a fixed coarsegrain.window ends after
// shear.end_time (the run's span in the message; a stop rule's window and
// "run" are the run's own). Checked by the analysis stages, and by
// lsc-shear --print-settings, so that Makefile.runs' stamps stop a study
// before any stage runs; a shear by hand may stop before the scene's window.
void check_window_in_run(const SceneConfig& c);
// The steps per contact of the default time-step rule: run.steps_per_contact,
// or with 0 the shape's, each on the Pareto front of cost and error of the
// step sweeps (docs/accuracy.md, Time step): 15 for spheres, 10 for rigid
// chains (measured at AR 5; the rule's contact time, of two lone smallest
// spheres, is the shortest a chain's sphere can have, whose body adds mass).
Scalar steps_per_contact(const SceneConfig& c);
// The smallest constituent-sphere radius of the scene's particles.
Scalar min_sphere_radius(const SceneConfig& c);

// Parses TOML text (missing keys keep their defaults; unknown keys are
// errors) and checks the values, but not the relations between settings
// (checked once the overrides are in: SceneFlags::resolve, validate) nor
// the time-step bound, which only the stages that integrate check.
// `origin` names the source in messages.
SceneConfig parse_config(const std::string& toml_text, const std::string& origin);
// A configuration stored in a file (its /config: to_toml, every key). A
// key the file lacks (made before the setting) reads as what the programs
// ran then, not today's default: run.precision "double", cell.wall_lattice
// "square", cell.split_row_density 1, run.max_overlap 0.5 (every file has
// run.steps_per_contact: the key is as old as the stored configuration).
SceneConfig parse_stored_config(const std::string& toml_text, const std::string& origin);
SceneConfig load_config(const std::string& path);
// Sets one value by its dotted key ("material.friction") from TOML value
// text ("0.4", "[25, 25, 20]"), then validates the values (not yet the
// relations between settings and the time-step bound, which depend on
// several of them: call validate()).
void set_value(SceneConfig& c, const std::string& dotted_key, const std::string& value);
// The settings ("section.key") whose values differ between a and b, each
// as "section.key = <a> -> <b>", in the order of the scene table (a key of
// one only, another law's, as "(none)"; those of b only last).
std::vector<std::string> config_differences(const SceneConfig& a, const SceneConfig& b);

// The stages, and the settings each takes from the scene file: its own
// sections. The others it takes from its input, as the earlier stages fixed
// them, so that a change of the scene reruns only the stages whose settings
// changed (Makefile.runs' stamps); a --set of one that differs from the
// input's is still refused (refuse_changes).
enum class Stage { generate, fill, shear, coarsegrain, profiles };
// Setting prefixes ("section." or "section.key") stage `s` takes from the
// scene: generate every one (it has no input), fill the cell, material
// (and wall_material), run and fill sections, shear the wall speed,
// material (and wall_material), run, shear and the
// analysis sections (its stop rule watches them), coarsegrain its section,
// profiles its section.
std::vector<std::string> stage_settings(Stage s);
// `stored` (the input's settings) with those of `scene` that stage s takes.
SceneConfig take_stage_settings(Stage s, const SceneConfig& stored, const SceneConfig& scene);
// The settings that decide stage s's output, as "section.key = value"
// lines: those it takes, without run.threads (results do not depend on it)
// and, for a shear without a stop rule, without the analysis sections.
// generate: only particles.*. Makefile.runs stamps each stage with it.
std::string stage_stamp(Stage s, const SceneConfig& c);

// Throws UsageError naming every setting of `requested` that differs from
// `stored` (read from `source`) and that a stage before `s` fixed: the
// settings table's "fixed by" column (config.cpp): particles.* by
// lsc-generate; the cell (but its wall speed) and fill.* by lsc-fill;
// material.*, wall_material.*, run.*, shear.* and the wall speed by lsc-shear;
// coarsegrain.* (but its window) by lsc-coarsegrain; profiles.* and the
// window by lsc-profiles; run.threads by none. Followed by `advice`.
void refuse_fixed(const SceneConfig& stored, const SceneConfig& requested, Stage s, const std::string& source,
                  const std::string& advice);
// Throws UsageError naming every setting of `requested` that differs from
// `stored` (read from `source`), starts with one of `fixed` ("" = any) and
// with none of `except`, followed by `advice` (what to do instead).
void refuse_changes(const SceneConfig& stored, const SceneConfig& requested,
                    const std::vector<std::string>& fixed, const std::string& source,
                    const std::string& advice, const std::vector<std::string>& except = {});

// The built-in default scene (pipelines/lsc.toml's values).
inline SceneConfig default_config() { return SceneConfig{}; }

}  // namespace lsc
