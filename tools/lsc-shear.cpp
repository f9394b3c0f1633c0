// lsc-shear: move the walls at +-V0/2 and run to the end time -> sheared.h5.
#include <fmt/core.h>

#include "libcommon/analysis/shear_monitor.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/stages.hpp"
#include "scene_flags.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace lsc;
  CLI::App app{
      "Shear the filled cell: the y<0 wall moves at +V0/2, the y>0 wall at -V0/2; snapshots "
      "(bodies and contacts) every output interval, a light per-step series, checkpoints"};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input = "filled.h5", output = "sheared.h5", extend;
  bool resume = false, fresh = false, finish = false, quiet = false;
  app.add_option("-i,--input", input,
                 "filled state from lsc-fill, or a sheared file to go on from (its final state, clock and "
                 "contacts; the output holds the new run: e.g. another --mu or cell.shear_speed)");
  app.add_option("-o,--output", output, "output snapshot file");
  app.add_flag("--resume", resume, "continue from the last checkpoint in <output>.partial/");
  app.add_flag("--fresh", fresh,
               "remove the checkpoints of an earlier run in <output>.partial/ and start again (without "
               "--resume or --fresh, checkpoints there are refused)")
      ->excludes("--resume");
  app.add_flag("--finish", finish,
               "with --resume: end at the last checkpoint in <output>.partial/ and write <output> from the "
               "checkpoints (a run a guard stopped; the end time recorded is the time reached)")
      ->needs("--resume");
  app.add_option(
      "--extend", extend,
      "continue a previous sheared.h5 (from its final state) to --end-time, merged into the output; "
      "output, series and checkpoint intervals and the analysis may change, the physics not");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kMu | SceneFlags::kEndTime | SceneFlags::kDt | SceneFlags::kThreads);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (flags.print_stamp(Stage::shear, extend.empty() ? "" : "extend = \"" + extend + "\"\n")) return 0;

  const OutputClaim claim(output, {input, extend, flags.config_path});
  install_stop_signals();
  const std::string source = extend.empty() ? input : extend;
  const bool sheared = !extend.empty() || kind_of(source) == "snapshots";  // go on from its final state
  const h5::File in = open_checked(source, sheared ? "snapshots" : "state");
  const std::string stored_toml = read_provenance(in).config_toml;
  const SceneConfig c = flags.resolve(Stage::shear, stored_toml, source + ":/config");
  refuse_fixed(parse_stored_config(stored_toml, source + ":/config"), c, Stage::shear, source,
               "make a new case (lsc-generate, lsc-fill) instead");
  if (sheared && !in.exists("final")) throw Error(source + ": no /final state to go on from");
  State initial = read_state(in.open_group(sheared ? "final" : "state"));
  const Scalar overlap = max_relative_overlap(initial);
  // Contact deformations of a settled bed are a few % of a radius; beyond
  // the scene's limit (the run guards') it is an overlapping, broken state.
  if (overlap > c.max_overlap)
    throw Error(
        fmt::format("{}: overlapping initial particles (largest overlap {:.3g} of the smaller radius, "
                    "limit {:g}, run.max_overlap)",
                    source, overlap, c.max_overlap));
  ShearOptions o;
  o.output = output;
  o.resume = resume;
  o.finish = finish;
  o.fresh = fresh;
  o.extend = extend;
  if (sheared && extend.empty()) o.continues = input;
  o.command_line = command_line(argc, argv);
  o.progress = !quiet;
  // The stop rule (shear.stop_steady_strain) waits for the A/B series too.
  ShearMonitor monitor(c);
  if (c.stop_steady_strain > 0) monitor.check(initial);
  o.watch = [&monitor](const std::vector<std::string>& files, SteadyState& s) {
    for (const std::string& f : files) monitor.add_file(f);
    monitor.add_to(s);
  };
  shear_cell(initial, c, o);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-shear", run, argc, argv); }
