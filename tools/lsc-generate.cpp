// lsc-generate: particle sizes and shape of a scene -> particles.h5.
#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "scene_flags.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace lsc;
  CLI::App app{
      "Generate N equivalent diameters uniform in <d> +- spread, the shape (AR) and the material -> "
      "particles.h5"};
  app.set_version_flag("--version", LSC_VERSION);
  std::string output = "particles.h5";
  app.add_option("-o,--output", output, "output file");
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kMu | SceneFlags::kShape | SceneFlags::kSeed);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (flags.print_stamp(Stage::generate)) return 0;
  const OutputClaim claim(output, {flags.config_path});
  const SceneConfig c = flags.resolve(Stage::generate);
  const std::vector<Scalar> d = generate_diameters(c);
  h5::AtomicFile out(output);
  write_provenance(out.file(), "particles", {"lsc-generate", command_line(argc, argv), c.to_toml()});
  h5::Group g = out.file().create_group("particles");
  g.write("diameter", d, "m");
  g.set_attr("aspect_ratio", static_cast<int64_t>(c.aspect_ratio));
  write_template(g.create_group("template"), c.particle());
  g.set_attr("seed", c.seed);
  out.commit();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-generate", run, argc, argv); }
