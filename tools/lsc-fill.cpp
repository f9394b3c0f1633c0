// lsc-fill: build the cell, place the particles, settle them -> filled.h5.
#include <cstdio>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "libcommon/scene/stages.hpp"
#include "libcommon/scene/thermo.hpp"
#include "scene_flags.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace lsc;
  CLI::App app{
      "Fill the linear split-bottom shear cell: place particles without overlap and let them "
      "settle under gravity -> filled.h5 (state at t = 0 and the filling height H)"};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input = "particles.h5", output = "filled.h5";
  app.add_option("-i,--input", input, "particles file from lsc-generate");
  app.add_option("-o,--output", output, "output file");
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kMu | SceneFlags::kDt | SceneFlags::kThreads);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (flags.print_stamp(Stage::fill)) return 0;

  const OutputClaim claim(output, {input, flags.config_path});
  install_stop_signals();
  const h5::File in = open_checked(input, "particles");
  const SceneConfig stored = parse_stored_config(read_provenance(in).config_toml, input + ":/config");
  const SceneConfig c = flags.resolve(Stage::fill, stored.to_toml(), input + ":/config");
  refuse_fixed(stored, c, Stage::fill, input, "generate new particles (lsc-generate) instead");
  const h5::Group pg = in.open_group("particles");
  const std::vector<Scalar> d = pg.read_f64("diameter");
  // The template the particles were made for (files before it was stored: the scene's).
  if (pg.exists("template")) {
    const ParticleTemplate t = read_template(pg.open_group("template")), want = c.particle();
    if (t.offsets != want.offsets || t.radii != want.radii)
      throw Error(input + ":/particles/template: a " + t.shape + " of " + std::to_string(t.n) +
                  ", not the scene's particles (" + want.shape + " of " + std::to_string(want.n) + ")");
  }
  for (Scalar v : d)
    if (!(std::isfinite(v) && v > 0)) throw Error(input + ":/particles/diameter: non-positive or NaN value");

  FillResult r = fill_cell(c, d, !quiet, output);
  const Scalar height = bed_height(r.state, c);
  h5::AtomicFile out(output);
  write_provenance(out.file(), "state", {"lsc-fill", command_line(argc, argv), c.to_toml()});
  h5::Group g = out.file().create_group("state");
  write_state(g, r.state);
  h5::Group fill = out.file().create_group("fill");
  fill.set_attr("height", height, "m");
  fill.set_attr("settle_time", r.settle_time, "s");
  fill.set_attr("kinetic_ratio", r.kinetic_ratio);
  out.commit();
  publish_log(output);
  std::fprintf(stderr, "lsc-fill: settled after %.3g s, H = %.4g m\n", r.settle_time, height);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-fill", run, argc, argv); }
