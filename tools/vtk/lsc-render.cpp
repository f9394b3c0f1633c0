// lsc-render: one snapshot rendered off-screen to PNG (side view along -x).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <vector>

#include "../parse_flags.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/vtk/vtk_render.hpp"

namespace {

using namespace lsc;

int run(int argc, char** argv) {
  CLI::App app{
      "Render one snapshot of an lsc state or snapshot file to PNG: the cell seen along -x "
      "(y to the right, z up), spheres scaled by radius, particles coloured by cos^2(theta_x), "
      "walls grey. Needs an X display with OpenGL; without one run under xvfb-run -a."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input, output;
  long snapshot = -1;
  std::vector<int> size{1200, 900};
  app.add_option("-i,--input", input, "state (filled.h5) or snapshots (sheared.h5) file")->required();
  app.add_option("--snapshot", snapshot, "snapshot index K (default -1: the last)");
  app.add_option("-o,--output", output, "PNG file to write")->required();
  app.add_option("--size", size, "image width and height [pixels]")->expected(2);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  require(snapshot >= -1, "--snapshot", "must be >= 0 (or -1 for the last)", static_cast<double>(snapshot));
  for (const int v : size) require(v >= 16 && v <= 16384, "--size", "must lie in [16, 16384]", v);
  const OutputClaim claim(output, {input});
  viz::render_file(input, snapshot, output, {size[0], size[1]});
  std::printf("%s\n", output.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-render", run, argc, argv); }
