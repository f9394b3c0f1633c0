// lsc-profiles: the profiles of SPEC §4 (fields.h5 + sheared.h5 -> profiles.h5):
// layers and slices of the bed, pressure, stress, packing fraction and rod
// alignment at positions A and B vs z and t, middle-layer profiles vs y, the
// free surface, the shear band, and a Laguerre-cell packing fraction.
// Layout: docs/hdf5-schema.md, section "profiles.h5".
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "libcommon/analysis/fields_file.hpp"
#include "libcommon/analysis/profiles_file.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/base/text_file.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#ifndef LSC_NO_CGAL
#include "libcommon/analysis/voronoi.hpp"
#endif
#include "parse_flags.hpp"
#include "scene_flags.hpp"

namespace {

using namespace lsc;

// lsc-profiles --from-profiles: the summary of a profiles.h5 with the present
// window estimators, its window and steady state as stored.
int resummarize(const std::string& input, const std::string& summary, const std::vector<double>& window,
                const SceneFlags& flags) {
  if (summary.empty()) throw UsageError("--from-profiles needs --summary (the summary.json to write)");
  if (!window.empty()) throw UsageError("--from-profiles keeps the stored window: leave out --window");
  if (!flags.config_path.empty() || !flags.sets.empty())
    throw UsageError("--from-profiles takes no scene settings: the profiles file's are used");
  const OutputClaim claim(summary, {input, flags.config_path});
  h5::File f = open_checked(input, "profiles");
  Profiles p = read_profiles_series(f, input);
  window_estimates(p);
  write_text_atomic(summary, summary_json(p));
  std::printf("lsc-profiles: %s from %s (%zu snapshots in the window)\n", summary.c_str(), input.c_str(),
              p.window.size());
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{
      "Profiles of SPEC §4 from coarse-grained fields (kind \"fields\") and the snapshot series "
      "they came from (kind \"snapshots\"), written as kind \"profiles\"."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string fields_path, snaps_path, output, summary, from_profiles;
  std::vector<double> window;
  int voronoi_snapshots = 5;
  CLI::Option* fields_opt = app.add_option("--fields", fields_path, "coarse-grained fields, e.g. fields.h5");
  CLI::Option* snaps_opt =
      app.add_option("--snapshots", snaps_path, "the snapshot series coarse-grained, e.g. sheared.h5");
  CLI::Option* out_opt = app.add_option("-o,--output", output, "profiles file to write, e.g. profiles.h5");
  CLI::Option* from_opt = app.add_option(
      "--from-profiles", from_profiles,
      "instead: re-derive the summary (--summary, required) from this profiles.h5's series, window and "
      "steady state with the present estimators (the window cannot change)");
  from_opt->excludes(fields_opt)->excludes(snaps_opt)->excludes(out_opt);
  app.add_option("--summary", summary,
                 "summary of the window averages (JSON) to write (default: summary.json beside --output)");
  app.add_option("--window", window,
                 "averaging window BEGIN END [s] (default: [coarsegrain] window of the config)")
      ->expected(2);
  app.add_option("--voronoi-snapshots", voronoi_snapshots,
                 "window snapshots (evenly spaced) for the Laguerre packing fraction; 0 = none "
                 "(default 5)");
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kThreads);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (!from_profiles.empty()) return resummarize(from_profiles, summary, window, flags);
  if (fields_path.empty() || snaps_path.empty() || output.empty())
    throw UsageError("--fields, --snapshots and --output are required (or --from-profiles)");
  if (summary.empty()) summary = (std::filesystem::path(output).parent_path() / "summary.json").string();
  if (!window.empty()) {
    require(std::isfinite(window[0]), "--window BEGIN", "must be finite", window[0]);
    require(std::isfinite(window[1]) && window[1] > window[0], "--window END", "must be finite and > BEGIN",
            window[1]);
    flags.sets.push_back(
        fmt::format("coarsegrain.window=[{:.17g}, {:.17g}]", window[0], window[1]));  // as --set
  }
  if (flags.print_stamp(Stage::profiles, fmt::format("voronoi_snapshots = {}\n", voronoi_snapshots), false))
    return 0;
  require(voronoi_snapshots >= 0, "--voronoi-snapshots", "must be >= 0", voronoi_snapshots);
  const OutputClaim claim(output, {fields_path, snaps_path, flags.config_path}),
      claim_summary(summary, {fields_path, snaps_path, output, flags.config_path});
  const double t_start = omp_get_wtime();

  // ---- inputs ----
  h5::File ff = open_checked(fields_path, "fields");
  h5::File sf = open_checked(snaps_path, "snapshots");
  const Provenance prov = read_provenance(ff);
  // Only the profiles' settings (and the window) may differ from the scene
  // of the fields file; the rest is what the run and the coarse-graining used.
  SceneConfig cfg = flags.resolve(Stage::profiles, prov.config_toml, fields_path + ": /config", false);
  refuse_fixed(parse_stored_config(prov.config_toml, fields_path + ": /config"), cfg, Stage::profiles,
               fields_path, "only profiles.*, coarsegrain.window and run.threads apply to the profiles");
  check_window_in_run(cfg);  // the run's end time as stored
  if (cfg.window_from_run) resolve_window(cfg, sf, SnapshotReader(sf), snaps_path);
  ProfilesOptions opt;
  opt.voronoi_snapshots = voronoi_snapshots;
#ifndef LSC_NO_CGAL
  opt.cell_volumes = laguerre_cell_volumes;
#endif
  const Profiles p = compute_profiles(read_profiles_data({ff, sf, fields_path, snaps_path}), cfg, opt);

  h5::AtomicFile out(output);
  h5::File& f = out.file();
  write_provenance(f, "profiles", {"lsc-profiles", command_line(argc, argv), cfg.to_toml()});
  write_profiles(f, p);
  // summary.json first: Make tracks profiles.h5, which must not be newer
  // than a summary that a stop between the two writes left stale.
  write_text_atomic(summary, summary_json(p));
  out.commit();

  std::printf(
      "lsc-profiles: window [%g, %g] s: snapshots %s, H = %.4g m, "
      "P_A = %.4g +- %.2g Pa, P_B = %.4g +- %.2g Pa (window), W = %.4g m, steady from %.4g s, "
      "Voronoi: %s, %.2f s\n",
      cfg.window_begin, cfg.window_end, describe_window(p.time, p.window).c_str(), p.bed.layers.H,
      p.wA.pressure.mean, p.wA.pressure.se, p.wB.pressure.mean, p.wB.pressure.se, p.band_width_w.mean,
      p.steady.steady_from, p.have_voronoi ? "yes" : "absent", omp_get_wtime() - t_start);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-profiles", run, argc, argv); }
