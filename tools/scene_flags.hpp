// Flags shared by the stage programs: the scene file and single-value
// overrides that Make recipes use to sweep a study.
#pragma once
#include <fmt/core.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "libcommon/base/cli.hpp"
#include "libcommon/scene/config.hpp"
#include "parse_flags.hpp"

namespace lsc {

struct SceneFlags {
  std::string config_path;
  std::vector<std::string> sets;
  std::optional<double> mu, end_time, dt;
  // Integers as given, range-checked by the scene table as --set is (CLI11
  // would saturate 2^63 and above to the largest int64 without a word).
  std::optional<std::string> aspect_ratio, count, threads, seed;
  bool print_settings = false;

  // The single-value flags a stage takes (or-ed); --config and --set always.
  enum : unsigned { kMu = 1, kShape = 2, kSeed = 4, kEndTime = 8, kDt = 16, kThreads = 32 };

  // Adds the flags in `which`: only those the stage uses (a setting fixed
  // by an earlier stage is not offered; --set still names it, and is refused).
  void add_to(CLI::App& app, unsigned which) {
    const SceneConfig d = default_config();
    const auto def = [](auto v) { return fmt::format("; default: the scene's, built-in {}", v); };
    app.add_option("--config", config_path,
                   "scene file (TOML, see pipelines/lsc.toml); default: the scene stored in the input, else "
                   "the built-in one");
    app.add_option("--set", sets, "override one setting: section.key=value (repeatable)");
    app.add_flag("--print-settings", print_settings,
                 "print the settings that decide this stage's output (from --config and the overrides) as "
                 "TOML lines, and exit: Makefile.runs reruns a stage when they change");
    if (which & kMu)
      app.add_option("--mu", mu,
                     "friction coefficient [1] (material.friction" + def(d.material.friction) + ")");
    if (which & kShape) {
      app.add_option("--aspect-ratio", aspect_ratio,
                     "particle aspect ratio AR >= 1 [1] (particles.aspect_ratio" + def(d.aspect_ratio) + ")");
      app.add_option("--count", count, "number of particles (particles.count" + def(d.count) + ")");
    }
    if (which & kSeed) app.add_option("--seed", seed, "random seed (particles.seed" + def(d.seed) + ")");
    if (which & kEndTime)
      app.add_option("--end-time", end_time,
                     "end of the shear run [s] (shear.end_time" + def(d.end_time) + ")");
    if (which & kDt)
      app.add_option("--dt", dt, "time step [s] (run.dt; 0: the default rule" + def(d.dt) + ")");
    if (which & kThreads)
      app.add_option("--threads", threads,
                     "OpenMP threads (run.threads; 0: all cores" + def(d.threads) + ")");
  }

  // The scene: `stored` (from the input file) with the settings stage `s`
  // takes from --config (take_stage_settings), else --config, else the
  // built-in default; then the overrides in order. The time-step bound is
  // checked for the stages that integrate (not for the analysis stages).
  SceneConfig resolve(Stage s, const std::string& stored = "", const std::string& origin = "",
                      bool integrates = true) const {
    SceneConfig c = stored.empty() ? (config_path.empty() ? default_config() : load_config(config_path))
                    : config_path.empty() ? parse_stored_config(stored, origin)
                                          : take_stage_settings(s, parse_stored_config(stored, origin),
                                                                load_config(config_path));
    for (const std::string& kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw UsageError("--set " + kv + ": expected section.key=value");
      set_value(c, kv.substr(0, eq), kv.substr(eq + 1));
    }
    auto num = [](double v) {
      std::ostringstream o;
      o.precision(17);
      o << v;
      std::string s = o.str();
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // TOML float
      return s;
    };
    if (mu) set_value(c, "material.friction", num(*mu));
    if (end_time) set_value(c, "shear.end_time", num(*end_time));
    if (dt) set_value(c, "run.dt", num(*dt));
    const auto integer = [&c](const char* flag, const char* key, const std::optional<std::string>& v) {
      if (!v) return;
      const std::size_t sign = !v->empty() && ((*v)[0] == '-' || (*v)[0] == '+');
      if (v->size() == sign || v->find_first_not_of("0123456789", sign) != std::string::npos)
        throw UsageError(std::string(flag) + " " + *v + ": expected an integer");
      try {
        set_value(c, key, *v);
      } catch (const UsageError& e) {  // named by the flag given, not by the --set it stands for
        std::string m = e.what();
        const std::string set = "--set " + std::string(key) + "=" + *v + ": ";
        if (m.rfind(set, 0) == 0) m.erase(0, set.size());
        throw UsageError(std::string(flag) + " " + *v + ": " + m);
      }
    };
    integer("--aspect-ratio", "particles.aspect_ratio", aspect_ratio);
    integer("--count", "particles.count", count);
    integer("--seed", "particles.seed", seed);
    integer("--threads", "run.threads", threads);
    // run.steps_per_contact = 0: the shape's, written out by the stages
    // that integrate, so that their files record the steps they ran with
    // and they compare numbers (an analysis stage keeps its input's value).
    if (integrates && c.step_rule.steps_per_contact == 0)
      c.step_rule.steps_per_contact = steps_per_contact(c);
    c.validate(integrates);
    if (c.threads > 0) omp_set_num_threads(c.threads);
    return c;
  }

  // With --print-settings: prints stage_stamp of the scene and the overrides
  // (no input read: a stage whose shape comes from its input is told the
  // case's by --set particles.aspect_ratio, as Makefile.runs does, for the
  // shape's step and its bound), then `extra` (lines for the program's own
  // flags that change its output), and returns true: the program then exits.
  bool print_stamp(Stage s, const std::string& extra = "", bool integrates = true) const {
    if (!print_settings) return false;
    const SceneConfig c = resolve(s, "", "", integrates);
    // The shear's stamp sees the run's end time (its flags) and the scene's
    // window: a window after the end stops make before any stage runs.
    if (s == Stage::shear) check_window_in_run(c);
    std::fputs((stage_stamp(s, c) + extra).c_str(), stdout);
    return true;
  }
};

}  // namespace lsc
