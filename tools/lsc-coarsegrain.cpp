// lsc-coarsegrain: coarse-grained fields of a snapshot series (sheared.h5 ->
// fields.h5): packing fraction, velocity, kinetic/contact/total stress and
// pressure on a y-z grid per snapshot, their window average and standard
// deviation, the shear-band fit per height and the bed height.
// Layout: docs/hdf5-schema.md, section "fields.h5".
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <vector>

#include "libcommon/analysis/fields_file.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#include "parse_flags.hpp"
#include "scene_flags.hpp"

namespace {

using namespace lsc;

int run(int argc, char** argv) {
  CLI::App app{
      "Coarse-grains a snapshot series (kind \"snapshots\") into fields on a y-z grid "
      "(kind \"fields\"): packing fraction, velocity, stress, pressure, shear band, bed height."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input, output;
  double cell_size = 0;
  std::vector<double> window;
  app.add_option("-i,--input", input, "snapshot series, e.g. sheared.h5")->required();
  app.add_option("-o,--output", output, "fields file to write, e.g. fields.h5")->required();
  app.add_option("--cell-size", cell_size,
                 "cell size [m] (default: [coarsegrain] cell_size, or a quarter of the mean diameter / "
                 "half the rods' sphere diameter)");
  app.add_option("--window", window, "averaging window BEGIN END [s] (default: [coarsegrain] window)")
      ->expected(2);
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kThreads);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (app.count("--cell-size")) require_positive("--cell-size", cell_size);
  if (!window.empty()) {
    require(std::isfinite(window[0]), "--window BEGIN", "must be finite", window[0]);
    require(std::isfinite(window[1]) && window[1] > window[0], "--window END", "must be finite and > BEGIN",
            window[1]);
  }
  // The flags are overrides of their settings, as --set is.
  if (app.count("--cell-size")) flags.sets.push_back(fmt::format("coarsegrain.cell_size={:.17g}", cell_size));
  if (!window.empty())
    flags.sets.push_back(fmt::format("coarsegrain.window=[{:.17g}, {:.17g}]", window[0], window[1]));
  if (flags.print_stamp(Stage::coarsegrain, "", false)) return 0;

  const OutputClaim claim(output, {input, flags.config_path});
  const double t_start = omp_get_wtime();
  h5::File in = open_checked(input, "snapshots");
  const Provenance prov = read_provenance(in);
  // Only the coarse-graining (and the profiles' settings, carried on) may
  // differ from the run's scene; the rest is what the run used.
  SceneConfig cfg = flags.resolve(Stage::coarsegrain, prov.config_toml, input + ": /config", false);
  refuse_fixed(parse_stored_config(prov.config_toml, input + ": /config"), cfg, Stage::coarsegrain, input,
               "only coarsegrain.*, profiles.* and run.threads apply to coarse-graining");
  check_window_in_run(cfg);  // the run's end time as stored
  const SnapshotReader reader(in);
  resolve_window(cfg, in, reader, input);
  const FieldsSetup setup = setup_fields(reader, cfg, input);

  h5::AtomicFile out(output);
  h5::File& f = out.file();
  write_provenance(f, "fields", {"lsc-coarsegrain", command_line(argc, argv), cfg.to_toml()});
  const FieldsSummary sum = write_fields(f, reader, cfg, setup);
  out.commit();

  std::printf(
      "lsc-coarsegrain: window [%g, %g] s: snapshots %s, grid %d x %d cells of %.4g x %.4g mm, "
      "H = %.4g m, middle-layer band width W = %.4g m (%d rows), %.2f s\n",
      cfg.window_begin, cfg.window_end, describe_window(reader.times(), setup.in_window).c_str(),
      setup.grid.ny, setup.grid.nz, setup.grid.hy * 1e3, setup.grid.hz * 1e3, sum.bed_height, sum.band.mean,
      sum.band.rows, omp_get_wtime() - t_start);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-coarsegrain", run, argc, argv); }
