// lsc-dump: a state or snapshot file -> LAMMPS data file and text dumps
// (OVITO reads both), for the peers and for viewers of the LAMMPS world.
#include <memory>
#include <sstream>

#include "libcommon/base/cli.hpp"
#include "libcommon/base/output_claim.hpp"
#include "libcommon/base/text_file.hpp"
#include "libcommon/io/lammps.hpp"
#include "libcommon/io/schema.hpp"
#include "parse_flags.hpp"

namespace {

using namespace lsc;

// The states of `input`: its one state, or its snapshots (all: k = -1; the
// last: k = -2; or number k).
std::vector<State> states_of(const std::string& input, long k) {
  const h5::File f = h5::File::open(input);
  if (f.has_attr("kind") && f.attr_string("kind") == "state") {
    check_kind(f, "state");
    return {read_state(f.open_group("state"))};
  }
  check_kind(f, "snapshots");
  const SnapshotReader r(f);
  if (r.size() == 0) throw Error(input + ": no snapshots");
  if (k >= static_cast<long>(r.size()))
    throw UsageError("--snapshot " + std::to_string(k) + ": " + input + " has " + std::to_string(r.size()));
  const State init = r.initial();
  if (k == -2) k = static_cast<long>(r.size()) - 1;  // the last only
  std::vector<State> out;
  for (std::size_t i = k < 0 ? 0 : std::size_t(k); i < (k < 0 ? r.size() : std::size_t(k) + 1); ++i)
    out.push_back(snapshot_state(init, r.read_bodies(i)));
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{
      "Write a state (filled.h5) or snapshots (sheared.h5) as a LAMMPS data file (atom_style hybrid sphere "
      "molecular, SI units; rods as molecules, walls type 2) and as LAMMPS text dumps, one frame per "
      "snapshot: per constituent sphere, and per particle with orientation and shape (OVITO)"};
  app.set_version_flag("--version", LSC_VERSION);
  std::string input, data, spheres, particles;
  long snapshot = -1;
  app.add_option("-i,--input", input, "state or snapshots file")->required();
  app.add_option("--snapshot", snapshot, "only snapshot K (default: all in the dumps, the last in --data)");
  app.add_option("--data", data, "LAMMPS data file to write");
  bool granular = false;
  app.add_flag("--granular", granular,
               "write the data file in LIGGGHTS' atom_style granular layout (spheres only)");
  app.add_option("--dump", spheres,
                 "dump per constituent sphere to write (id mol type x y z vx vy vz radius)");
  app.add_option(
      "--particle-dump", particles,
      "dump per particle to write (id type x y z vx vy vz quatw quati quatj quatk shapex shapey shapez)");
  if (const int code = parse_flags(app, argc, argv); code >= 0) return code;
  require(snapshot >= -1, "--snapshot", "must be >= 0 (or -1 for all)", static_cast<double>(snapshot));
  if (data.empty() && spheres.empty() && particles.empty())
    throw UsageError("nothing to write: give --data, --dump or --particle-dump");
  std::vector<std::unique_ptr<OutputClaim>> claims;
  for (const std::string* o : {&data, &spheres, &particles})
    if (!o->empty()) claims.push_back(std::make_unique<OutputClaim>(*o, std::vector<std::string>{input}));
  // A data file alone needs only its snapshot (the last by default).
  const bool dumps = !spheres.empty() || !particles.empty();
  const std::vector<State> states = states_of(input, dumps ? snapshot : (snapshot >= 0 ? snapshot : -2));
  if (!data.empty()) {
    std::ostringstream out;
    write_lammps_data(out, states.back(), input + " at t = " + std::to_string(states.back().time) + " s",
                      granular);
    write_text_atomic(data, out.str());
  }
  if (!spheres.empty() || !particles.empty()) {
    std::ostringstream s_out, p_out;
    for (const State& s : states) {
      if (!spheres.empty()) write_lammps_dump_spheres(s_out, s, s.step);
      if (!particles.empty()) write_lammps_dump_particles(p_out, s, s.step);
    }
    if (!spheres.empty()) write_text_atomic(spheres, s_out.str());
    if (!particles.empty()) write_text_atomic(particles, p_out.str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return lsc::guarded_main("lsc-dump", run, argc, argv); }
