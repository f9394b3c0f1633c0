#include "libcommon/scene/stages.hpp"

#include <fmt/core.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/base/progress.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/steady.hpp"
#include "libcommon/scene/thermo.hpp"

namespace fs = std::filesystem;

namespace lsc {

Scalar scene_skin(const SceneConfig& c, const State& s) {
  Scalar sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < s.num_spheres(); ++k)
    if (!s.bodies.kinematic[s.spheres.body[k]]) {
      sum += 2 * s.spheres.r[k];
      ++n;
    }
  return c.skin * (n ? sum / n : c.mean_diameter);
}

namespace {

// The most steps one run (a fill or a shear to its end) may take: far above
// any study's (the paper's 500 s at 1e-5 s are 5e7), far below where the
// step counter or a day of wall time would run out. A step or an interval
// beyond it is a mistake (run.dt = 1e-300, an interval of 1e16 s).
constexpr double kMaxRunSteps = 1e10;

// Whole steps in `interval` (at least one); `setting` names it in the
// refusal of an interval beyond kMaxRunSteps steps.
int64_t steps_for(Scalar interval, Scalar dt, const char* setting) {
  const double n = interval / dt;
  if (!(n <= kMaxRunSteps))
    throw UsageError(
        fmt::format("{} = {:.4g} s is {:.3g} steps of {:.4g} s (at most {:.0e} a run); shorten "
                    "it, or raise the step (run.dt, run.steps_per_contact)",
                    setting, interval, n, dt, kMaxRunSteps));
  return std::max<int64_t>(1, std::llround(n));
}

// `unit` steps times the whole number nearest to interval / unit_interval
// (at least one), refused as steps_for beyond kMaxRunSteps.
int64_t whole_multiple(int64_t unit, Scalar interval, Scalar unit_interval, Scalar dt, const char* setting) {
  const double k = std::max(1.0, std::round(interval / unit_interval));
  if (!(k * double(unit) <= kMaxRunSteps)) steps_for(interval, dt, setting);  // throws, naming it
  return unit * static_cast<int64_t>(k);
}

// Wall time of a shear by part [s], printed at its end: what output and
// checkpoints cost besides the engine (docs/performance.md).
struct ShearTimes {
  double engine = 0, output = 0, checkpoint = 0, stop_rule = 0, merge = 0;
};
// Runs f, adding its wall time to `acc`.
template <class F>
void timed(double& acc, F&& f) {
  const double t0 = omp_get_wtime();
  f();
  acc += omp_get_wtime() - t0;
}
}  // namespace

FillResult fill_cell(const SceneConfig& c, const std::vector<Scalar>& diameters, bool progress,
                     const std::string& output) {
  State s = make_cell(c);
  // Pour in rounds: fill the cell up to the top of the side walls with
  // non-overlapping particles, let them fall for pour_time, repeat.
  const Scalar pour_time = 0.15;
  // After each placement all bodies, walls included, go in y order: the
  // engine gives each thread a contiguous range of bodies, which is then a
  // slab across y that the fill and the shear hardly mix (particles fall
  // and flow along x; docs/performance.md). The order is kept from here on:
  // indices stay stable in every file.
  auto pour = [&](std::size_t first) {
    const std::size_t n = place_particles(s, c, diameters, first, c.cell_length()[2]);
    permute_bodies(s, slab_order(s, 1));
    return n;
  };
  std::size_t placed = pour(0);
  if (placed == 0) throw Error("fill: cannot place a single particle in the cell; the cell is too small");
  // The step for every particle to be poured, not only the first pour's.
  const TimeStepPlan step = plan_time_step(c, step_radii(c, diameters));
  const Scalar dt = step.dt;
  Scalar mass = 0;
  for (Scalar d : diameters) mass += c.material.density * kPi / 6 * d * d * d;
  const Scalar scale = mass * c.gravity * c.mean_diameter;  // N <m> g <d>
  steps_for(c.fill_max_time, dt, "fill.max_time");          // the longest the fill may run
  const int64_t chunk = steps_for(c.fill_check_interval, dt, "fill.check_interval");
  Progress bar("lsc-fill " + short_name(output), c.fill_max_time, progress && !output.empty());
  std::unique_ptr<ThermoLog> log;
  if (!output.empty()) {
    log = std::make_unique<ThermoLog>(output, false, progress);
    log->line(run_header("lsc-fill", output, c, s, dt, step, c.fill_max_time) + " at most, until settled; " +
              std::to_string(placed) + " of " + std::to_string(diameters.size()) + " particles placed");
    log->line(step_accuracy_line(c, dt, step.radii));
    log->line(thermo_header());
  }
  const int64_t thermo_steps = steps_for(c.thermo_interval, dt, "run.thermo_interval");
  int64_t steps = 0, thermo_step = thermo_steps;
  FillResult r;
  for (;;) {
    Simulation sim(s, dt, scene_skin(c, s));
    sim.set_guards(scene_guards(c));
    sim.set_interrupt(&stop_requested);  // a stop signal ends even a long interval at once
    sim.set_predicted_velocities(c.damping_velocity == "predicted");
    sim.set_mixed_precision(c.precision == "mixed");
    const Scalar pour_end = s.time + pour_time;
    for (;;) {
      sim.run(chunk);
      check_stop("fill");
      steps += chunk;
      r.kinetic_ratio = sim.kinetic_energy() / scale;
      if (log && steps >= thermo_step) {
        log->line(thermo_line(thermo_row(sim, c, 0), steps / bar.elapsed()));
        thermo_step += thermo_steps;
      }
      if (progress) bar.update(s.time, steps);
      if (s.time >= c.fill_max_time)
        throw Error("fill: not settled after " + std::to_string(c.fill_max_time) +
                    " s (E_kin / (N m g <d>) = " + std::to_string(r.kinetic_ratio) + ", " +
                    std::to_string(placed) + " of " + std::to_string(diameters.size()) +
                    " particles placed); raise fill.max_time");
      if (placed < diameters.size() && s.time >= pour_end) break;
      if (placed == diameters.size() && s.time >= c.fill_min_time &&
          r.kinetic_ratio < c.fill_kinetic_tolerance)
        break;
    }
    sim.store_history();
    if (placed == diameters.size()) break;
    const std::size_t more = pour(placed);
    if (more == 0)
      throw Error("fill: cannot place " + std::to_string(diameters.size()) +
                  " particles without overlap in the cell (" + std::to_string(placed) +
                  " fit); the cell is too small or N too large");
    placed += more;
  }
  if (progress) bar.finish(s.time, steps);
  if (log)
    log->line(
        fmt::format("# settled at t = {:.4g} s: H = {:.4g} m, E_kin / (N m g <d>) = {:.3g} (tolerance {:g})",
                    s.time, bed_height(s, c), r.kinetic_ratio, c.fill_kinetic_tolerance));
  r.settle_time = s.time;
  r.state = std::move(s);
  return r;
}

namespace {

void append_series(SnapshotWriter& w, const Simulation& sim) {
  const State& s = sim.state();
  SeriesRow row;
  row.time = s.time;
  row.kinetic_energy = sim.kinetic_energy();
  const std::vector<Contact> cs = sim.contacts();
  row.contacts = static_cast<int64_t>(cs.size());
  Scalar sum = 0;
  for (const Contact& k : cs) sum += overlap(s, k);
  row.mean_overlap = cs.empty() ? 0 : sum / cs.size();
  const WallForces wf = wall_forces(s, sim.sphere_forces());
  row.wall_force_lower = wf.lower;
  row.wall_force_upper = wf.upper;
  w.append_series(row);
}

std::string segment_path(const std::string& dir, int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "seg_%05d.h5", k);
  return (fs::path(dir) / buf).string();
}

void copy_series(SnapshotWriter& out, const SnapshotReader& in) {
  const State init = in.initial();
  for (std::size_t k = 0; k < in.size(); ++k) {
    const Snapshot snap = in.read(k);
    out.append(snapshot_state(init, snap), snap.contacts);
  }
  const Series se = in.series();
  for (std::size_t k = 0; k < se.size(); ++k)
    out.append_series({se.time[k], se.kinetic_energy[k], se.contacts[k], se.mean_overlap[k],
                       se.wall_force_lower[k], se.wall_force_upper[k]});
}

// The snapshot files of the run so far: the extended run (if any), then
// segments 0 .. n-1.
std::vector<std::string> files_so_far(const ShearOptions& o, const std::string& partial, int n) {
  std::vector<std::string> files;
  if (!o.extend.empty()) files.push_back(o.extend);
  for (int k = 0; k < n; ++k) files.push_back(segment_path(partial, k));
  return files;
}

// With shear.stop_steady_strain > 0: the steady state of the run so far,
// from its per-step series and the series o.watch adds.
SteadyState steady_so_far(const ShearOptions& o, const std::string& partial, int segments) {
  const std::vector<std::string> files = files_so_far(o, partial, segments);
  Series all;
  for (const std::string& f : files) all.append(SnapshotReader(open_checked(f, "snapshots")).series());
  SteadyState s = steady_state_of(all);
  if (o.watch) o.watch(files, s);
  return s;
}

// Whether the run has been steady for stop_steady_strain by time t, with a
// window of that strain that starts at min_strain_before_window or later.
bool steady_long_enough(const SceneConfig& c, const SteadyState& s, Scalar t) {
  if (c.stop_steady_strain <= 0) return false;
  const Scalar per_s = c.shear_speed / c.wall_diameter;  // d_p per second
  const Scalar strain = (t - s.steady_from) * per_s;
  return std::isfinite(s.steady_from) && strain >= c.stop_steady_strain &&
         t * per_s - c.stop_steady_strain >= c.min_strain_before_window;
}

// The start of a shear: the filled state at t = 0, or a previous run's final
// state (extension), with the scene's physics applied.
State shear_start(const State& initial, const SceneConfig& c, const ShearOptions& o) {
  State start = initial;
  if (!o.extend.empty()) {
    const h5::File prev = open_checked(o.extend, "snapshots");
    if (!prev.exists("final")) throw Error(o.extend + ": no /final state to extend from");
    refuse_changes(parse_stored_config(read_provenance(prev).config_toml, o.extend + ":/config"), c, {""},
                   o.extend,
                   "an extension continues the same physics (other settings: a new stage, lsc-shear -i " +
                       o.extend + " -o <new file>)",
                   kExtensionMayChange);
    start = read_state(prev.open_group("final"));
  } else if (!o.continues.empty()) {
    // the clock and the contact history go on
  } else {
    start.time = 0;
    start.step = 0;
  }
  apply_physics(start, c);
  set_wall_velocities(start, c.shear_speed);
  return start;
}

// Steps of a shear: a whole number per output interval.
struct ShearPlan {
  Scalar dt, skin;
  int64_t n_out, n_ser, n_ck, n_thermo, first_step, last_step;
  int64_t timed_from = 0;  // the step this process started at (after a resume): steps/s count from it
  Provenance prov;
  Continuation cont;  // of an extension or a new stage
};

// The settings that changed from the file a run continues, for its provenance.
std::string changes_from(const std::string& file, const SceneConfig& c) {
  const SceneConfig before =
      parse_stored_config(read_provenance(open_checked(file, "snapshots")).config_toml, file);
  std::string out;
  for (const std::string& d : config_differences(before, c))
    if (d.rfind("run.threads", 0) != 0) out += (out.empty() ? "" : "; ") + d;
  return out;
}

ShearPlan plan_shear(State& start, const SceneConfig& c, const ShearOptions& o) {
  ShearPlan p;
  const Scalar dt0 = scene_time_step(c, start);
  p.dt = c.output_interval / std::ceil(c.output_interval / dt0 - 1e-9);
  // The step count at this step: a continuation at another output interval
  // (and so another step) starts on the new step grid.
  const Scalar k = std::round(start.time / p.dt);
  if (std::abs(k * p.dt - start.time) > 1e-6 * p.dt)
    throw UsageError(
        fmt::format("shear: the run continues at t = {:.9g} s, not a whole number of output "
                    "intervals ({:g} s, shear.output_interval); choose one that divides it",
                    start.time, c.output_interval));
  start.step = static_cast<int64_t>(k);
  p.skin = scene_skin(c, start);
  steps_for(c.end_time - start.time, p.dt, "shear.end_time");  // the run's length
  p.n_out = steps_for(c.output_interval, p.dt, "shear.output_interval");
  p.n_ser = steps_for(c.series_interval, p.dt, "shear.series_interval");
  // Thermo lines on series rows: the same numbers in both.
  p.n_thermo = whole_multiple(p.n_ser, c.thermo_interval, c.series_interval, p.dt, "run.thermo_interval");
  p.n_ck =
      whole_multiple(p.n_out, c.checkpoint_interval, c.output_interval, p.dt, "shear.checkpoint_interval");
  p.first_step = start.step;
  p.last_step = std::llround(c.end_time / p.dt);
  if (p.last_step <= p.first_step)
    throw Error("shear: end time " + std::to_string(c.end_time) + " s is not after the start time " +
                std::to_string(start.time) + " s");
  const std::string from = !o.extend.empty() ? o.extend : o.continues;
  p.prov = {"lsc-shear", o.command_line, c.to_toml()};  // the settings used
  if (!from.empty()) p.cont = {from, changes_from(from, c)};
  return p;
}

// Segments already on disk (resume) and the state to continue from; without
// --resume the partial folder starts empty.
int resume_segments(const std::string& partial, const SceneConfig& c, const ShearOptions& o, State& state) {
  if (o.finish && !fs::exists(segment_path(partial, 0)))  // before anything is touched
    throw Error("shear: --finish: no checkpoint in " + partial + " to end at");
  int seg = 0;
  if (!o.resume && !o.fresh && fs::exists(segment_path(partial, 0))) {
    while (fs::exists(segment_path(partial, seg))) ++seg;
    throw UsageError(
        fmt::format("shear: {} holds {} checkpoint(s) of an earlier run: --resume continues it, "
                    "--fresh removes them and starts again",
                    partial, seg));
  }
  if (o.resume && fs::exists(partial)) {
    while (fs::exists(segment_path(partial, seg))) ++seg;
    remove_stale_temporaries(segment_path(partial, seg));  // left by a killed run
    if (seg > 0) {
      const h5::File first = open_checked(segment_path(partial, 0), "snapshots");
      refuse_changes(parse_stored_config(read_provenance(first).config_toml, partial + ":/config"), c, {""},
                     "the checkpoints in " + partial,
                     "resume with the same settings (a longer run: --extend the finished "
                     "sheared.h5; other settings: start afresh without --resume)",
                     {"run.threads", "run.thermo_interval", "coarsegrain.", "profiles."});
      const h5::File f = open_checked(segment_path(partial, seg - 1), "snapshots");
      state = read_state(f.open_group("checkpoint"));
      std::fprintf(stderr, "lsc-shear: resuming at t = %.6g s from %s\n", state.time,
                   segment_path(partial, seg - 1).c_str());
    }
  } else {
    fs::remove_all(partial);
  }
  fs::create_directories(partial);
  return seg;
}

// One checkpoint segment: from `state` to the next checkpoint (or the end),
// snapshots and series into segment file `seg`, the state at its end as
// /checkpoint. A fresh engine per segment: resumed and straight runs do the
// same. A guard fault leaves no file of this segment (the previous
// checkpoint stays the one to resume from).
void run_segment(State& state, const SceneConfig& c, const ShearOptions& o, const ShearPlan& p,
                 const std::string& partial, int seg, Progress& bar, ThermoLog& log, ShearTimes& times) {
  const int64_t seg_end = std::min(p.last_step, (state.step / p.n_ck + 1) * p.n_ck);
  const Scalar t_start = state.time;
  h5::AtomicFile file(segment_path(partial, seg));
  write_provenance(file.file(), "snapshots", p.prov);
  write_continuation(file.file(), p.cont);
  try {
    const double t0 = omp_get_wtime();
    Simulation sim(state, p.dt, p.skin);
    sim.set_guards(scene_guards(c));
    sim.set_interrupt(&stop_requested);  // a stop signal ends even a long interval at once
    sim.set_predicted_velocities(c.damping_velocity == "predicted");
    sim.set_mixed_precision(c.precision == "mixed");
    times.engine += omp_get_wtime() - t0;
    SnapshotWriter w(file.file(), state);
    if (state.step == p.first_step && o.extend.empty()) {  // (a continuation's first snapshot is its start)
      timed(times.engine, [&] { sim.run(0); });            // forces of the initial state
      timed(times.output, [&] {
        w.append(state, sim.contacts());
        append_series(w, sim);
      });
      log.line(thermo_line(thermo_row(sim, c, c.shear_speed), 0));
    }
    while (state.step < seg_end) {
      const int64_t next =
          std::min({seg_end, (state.step / p.n_ser + 1) * p.n_ser, (state.step / p.n_out + 1) * p.n_out,
                    (state.step / p.n_thermo + 1) * p.n_thermo});
      timed(times.engine, [&] { sim.run(next - state.step); });
      if (stop_requested())
        check_stop("shear at t = " + std::to_string(state.time) + " s (checkpoints kept in " + partial +
                   "; --resume continues)");
      timed(times.output, [&] {
        if (state.step % p.n_ser == 0) append_series(w, sim);
        if (state.step % p.n_out == 0) w.append(state, sim.contacts());
        if (state.step % p.n_thermo == 0 || state.step == p.last_step)
          log.line(
              thermo_line(thermo_row(sim, c, c.shear_speed), (state.step - p.timed_from) / bar.elapsed()));
      });
      if (o.progress) bar.update(state.time, state.step - p.first_step);
    }
    sim.store_history();
    timed(times.output, [&] { w.flush(); });
  } catch (const GuardError& e) {
    throw GuardError(std::string(e.what()) + "; run stopped, last checkpoint at t = " +
                     std::to_string(t_start) + " s" + (seg > 0 ? " in " + partial : " (the start)"));
  }
  timed(times.checkpoint, [&] {
    write_state(file.file().create_group("checkpoint"), state);
    file.commit();
  });
}

// Merges the previous run (when extending) and every segment into
// <output>, with the final state.
void merge_segments(const ShearOptions& o, const std::string& partial, int segments, const Provenance& prov,
                    const Continuation& cont, const State& state, const SteadyState* steady, bool stopped) {
  h5::AtomicFile out(o.output);
  write_provenance(out.file(), "snapshots", prov);
  write_continuation(out.file(), cont);
  {
    std::unique_ptr<SnapshotWriter> w;
    if (!o.extend.empty()) {
      const h5::File prev = open_checked(o.extend, "snapshots");
      const SnapshotReader r(prev);
      w = std::make_unique<SnapshotWriter>(out.file(), r.initial());
      copy_series(*w, r);
    }
    for (int k = 0; k < segments; ++k) {
      check_stop("shear: merging " + partial + " (checkpoints kept; --resume merges them)");
      const h5::File f = open_checked(segment_path(partial, k), "snapshots");
      const SnapshotReader r(f);
      if (!w) w = std::make_unique<SnapshotWriter>(out.file(), r.initial());
      copy_series(*w, r);
    }
    w->flush();
  }
  write_state(out.file().create_group("final"), state);
  // The stop rule: the series it watched, and when they were all steady if
  // it stopped the run.
  if (steady) {
    std::string names;
    for (const std::string& n : steady->names) names += (names.empty() ? "" : ",") + n;
    out.file().open_group("final").set_attr("steady_series", names);
    if (stopped) out.file().open_group("final").set_attr("steady_from", steady->steady_from, "s");
  }
  out.commit();
}

// The log's last line: the wall time of this run and its parts.
std::string wall_time_line(const ShearTimes& times, double total) {
  const double other = total - times.engine - times.output - times.checkpoint - times.stop_rule - times.merge;
  auto part = [&](double t) {
    return fmt::format("{:.3g} s ({:.1f} %)", t, 100 * t / std::max(total, 1e-300));
  };
  return fmt::format(
      "# wall time {:.4g} s: engine {}, snapshots and series {}, checkpoints {}, stop rule {}, merge {}, "
      "other {}",
      total, part(times.engine), part(times.output), part(times.checkpoint), part(times.stop_rule),
      part(times.merge), part(other));
}

}  // namespace

Scalar stop_rule_window_begin(const SceneConfig& c, Scalar t_end, Scalar steady_from) {
  const Scalar begin = t_end - c.stop_steady_strain * c.wall_diameter / c.shear_speed;
  return std::isfinite(steady_from) ? std::max(begin, steady_from) : begin;
}

SceneConfig shear_settings_used(const SceneConfig& c, const SteadyState& steady, Scalar t, bool stopped,
                                bool finish) {
  SceneConfig used = c;
  if (!stopped && !(finish && t < c.end_time)) return used;
  used.end_time = t;
  const bool steady_known = std::isfinite(steady.steady_from);
  if (c.stop_steady_strain > 0) {
    used.window_from_run = false;  // the rule's window, recorded
    used.window_end = t;
    used.window_begin = stop_rule_window_begin(c, t, steady.steady_from);
  } else if (!c.window_from_run) {
    used.window_end = std::min(c.window_end, t);
  }
  if (!used.window_from_run && !(used.window_begin < used.window_end))
    throw UsageError(
        fmt::format("shear: --finish at t = {:.4g} s: coarsegrain.window [{:.4g}, {:.4g}] s starts "
                    "after it; give one before it (--set coarsegrain.window=[begin,end])",
                    t, c.window_begin, c.window_end));
  const std::string how =
      stopped                     ? fmt::format("steady since t = {:.4g} s; stopped", steady.steady_from)
      : c.stop_steady_strain <= 0 ? std::string("finished at the last checkpoint")
      : steady_known
          ? fmt::format("finished at the last checkpoint (steady since t = {:.4g} s)", steady.steady_from)
          : std::string("finished at the last checkpoint (not steady)");
  const std::string window = used.window_from_run
                                 ? std::string("from the run")
                                 : fmt::format("{:.4g}-{:.4g} s", used.window_begin, used.window_end);
  std::fprintf(stderr, "lsc-shear: %s at t = %.4g s, window %s\n", how.c_str(), t, window.c_str());
  return used;
}

void shear_cell(const State& initial, const SceneConfig& c, const ShearOptions& o) {
  const double t_entry = omp_get_wtime();
  const std::string partial = o.output + ".partial";
  State state = shear_start(initial, c, o);
  ShearPlan plan = plan_shear(state, c, o);
  int seg = resume_segments(partial, c, o, state);
  plan.timed_from = state.step;
  Progress bar("lsc-shear " + short_name(o.output), c.end_time, o.progress);
  // The log of the latest run; a resume appends to it, from its checkpoint
  // (rows after it, of the interrupted run, are in the log before this line).
  ThermoLog log(o.output, seg > 0, o.progress);
  if (seg > 0) log.line(fmt::format("# resumed at t = {:.7g} s from the checkpoint", state.time));
  const TimeStepPlan step = plan_time_step(c, state);
  log.line(run_header("lsc-shear", o.output, c, state, plan.dt, step, c.end_time));
  log.line(step_accuracy_line(c, plan.dt, step.radii));
  log.line(thermo_header());
  const bool stops = c.stop_steady_strain > 0;
  SteadyState steady;
  ShearTimes times;
  if (stops && seg > 0) timed(times.stop_rule, [&] { steady = steady_so_far(o, partial, seg); });
  while (!o.finish && state.step < plan.last_step && !steady_long_enough(c, steady, state.time)) {
    run_segment(state, c, o, plan, partial, seg, bar, log, times);
    ++seg;
    if (stops) timed(times.stop_rule, [&] { steady = steady_so_far(o, partial, seg); });
  }
  if (o.progress) bar.finish(state.time, state.step - plan.first_step);
  const bool stopped = steady_long_enough(c, steady, state.time);
  const SceneConfig used = shear_settings_used(c, steady, state.time, stopped, o.finish);
  timed(times.merge, [&] {
    merge_segments(o, partial, seg, {"lsc-shear", o.command_line, used.to_toml()}, plan.cont, state,
                   stops ? &steady : nullptr, stopped);
  });
  fs::remove_all(partial);
  log.line(wall_time_line(times, omp_get_wtime() - t_entry));
  publish_log(o.output);
}

}  // namespace lsc
