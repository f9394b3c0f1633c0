// lsc-import: a LAMMPS/LIGGGHTS data file -> a state file (kind "state",
// as lsc-fill writes), so that a packing made elsewhere can be sheared.
#include <cmath>
#include <fstream>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/io/lammps.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"
#include "scene_flags.hpp"

namespace {

using namespace lsc;

int run(int argc, char** argv) {
  CLI::App app{
      "Read a LAMMPS or LIGGGHTS data file (atom_style sphere/granular, or hybrid sphere molecular with rods "
      "as "
      "molecules; SI units; type 2 = wall spheres) into a state file for lsc-shear. Material, gravity and "
      "the "
      "periodic axes come from the scene (--config, default the built-in one); the box from the file."};
  app.set_version_flag("--version", LSC_VERSION);
  std::string data, output;
  app.add_option("--data", data, "LAMMPS data file")->required();
  app.add_option("-o,--output", output, "state file to write, e.g. filled.h5")->required();
  SceneFlags flags;
  flags.add_to(app, SceneFlags::kMu | SceneFlags::kDt);
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  const OutputClaim claim(output, {data, flags.config_path});
  SceneConfig c = flags.resolve(Stage::generate);  // no input: every setting from the scene
  std::ifstream in(data);
  if (!in) throw Error(data + ": cannot open");
  const State s = read_lammps_data(in, data, make_cell(c));
  // The scene records what the state is: its cell length along the
  // periodic x (checked), its particle count (taken) and shape (the
  // scene's, a chain's length taken from the data; every particle checked).
  // The walls and the split are placed by y (wall_side) and the floor at
  // z = 0: the box must be the scene's cell, as lsc-dump writes it.
  const Domain want = make_cell(c).domain;
  for (int a = 0; a < 3; ++a)
    if (std::abs(s.domain.lo[a] - want.lo[a]) > 1e-9 * c.cell_length()[a] ||
        std::abs(s.domain.hi[a] - want.hi[a]) > 1e-9 * c.cell_length()[a])
      throw UsageError(data + ": the box spans " + std::string("xyz").substr(a, 1) + " = [" +
                       std::to_string(s.domain.lo[a]) + ", " + std::to_string(s.domain.hi[a]) +
                       "] m, the scene's cell [" + std::to_string(want.lo[a]) + ", " +
                       std::to_string(want.hi[a]) +
                       "] m (y centred on the split, the floor's sphere centres at z = 0); set cell.size and "
                       "cell.wall_diameter, or move the packing");
  c.count = static_cast<int>(particle_count(s));
  if (c.shape == "chain" && c.count > 0)
    c.aspect_ratio = s.bodies.count[first_particle(s)];  // n from the data
  check_particles_are(s, c.particle(), data);
  const Scalar overlap = max_relative_overlap(s);
  if (overlap > c.max_overlap)
    throw Error(data + ": overlapping particles (largest overlap " + std::to_string(overlap) +
                " of the smaller radius, limit " + std::to_string(c.max_overlap) + ", run.max_overlap)");
  h5::AtomicFile out(output);
  write_provenance(out.file(), "state", {"lsc-import", command_line(argc, argv), c.to_toml()});
  write_state(out.file().create_group("state"), s);
  out.commit();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-import", run, argc, argv); }
