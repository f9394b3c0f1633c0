// lsc-vtk: lsc HDF5 files (state, snapshots, fields) to VTK XML files for ParaView.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "../parse_flags.hpp"
#include "libcommon/base/cli.hpp"
#include "libcommon/vtk/vtk_export.hpp"

namespace {

using namespace lsc;

int run(int argc, char** argv) {
  CLI::App app{
      "Export an lsc state (filled.h5) or snapshot file (sheared.h5) and/or a fields file "
      "(fields.h5) to VTK XML files (.vtp, .vtr, .pvd) that open in ParaView."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input, fields, out_dir;
  int every = 1;
  app.add_option("-i,--input", input,
                 "state or snapshots file: particles_<k>.vtp, walls_<k>.vtp, "
                 "particles.pvd, walls.pvd");
  app.add_option("--fields", fields, "fields file: fields.vtr and band.vtp");
  app.add_option("-o,--output-dir", out_dir, "directory for the VTK files (created if missing)")->required();
  app.add_option("--every", every, "export every N-th snapshot (k = 0, N, 2N, ...)");
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  if (input.empty() && fields.empty()) throw UsageError("give --input and/or --fields");
  require(every >= 1, "--every", "must be an integer >= 1", every);

  if (!input.empty()) {
    const viz::ExportResult r = viz::export_particles(input, out_dir, every);
    std::printf("%s: %zu snapshot(s), %zu file(s) in %s (particles.pvd, walls.pvd)\n", input.c_str(),
                r.frames, r.files.size(), out_dir.c_str());
  }
  if (!fields.empty()) {
    const viz::ExportResult r = viz::export_fields(fields, out_dir, every);
    std::printf("%s: %zu snapshot(s), %zu file(s) in %s (fields.vtr, band.vtp, fields.pvd)\n", fields.c_str(),
                r.frames, r.files.size(), out_dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-vtk", run, argc, argv); }
