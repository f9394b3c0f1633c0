// The series of positions A and B and of the band width of a shear, snapshot
// by snapshot from its bodies and contacts, the way lsc-coarsegrain and
// lsc-profiles compute them (the same grid, bed height, layers, columns and
// band fits), for the stop rule of lsc-shear: with shear.stop_steady_strain
// a run stops once these, too, have been steady for that strain, so that the
// averaging window starts after every series that lsc-profiles checks.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "libcommon/analysis/coarsegrain.hpp"
#include "libcommon/analysis/profiles.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"
#include "libcommon/scene/steady.hpp"

namespace lsc {

class ShearMonitor {
 public:
  explicit ShearMonitor(const SceneConfig& cfg) : cfg_(cfg) {}

  // Adds the snapshots of a snapshot series file that were not added at an
  // earlier call (the files of one run, in order).
  void add_file(const std::string& path);
  // Adds one snapshot; `statics` is the series' /initial. The first one
  // (the filled state) fixes the grid, the bed height and the columns.
  void add(const State& statics, const Snapshot& s);

  // Throws lsc::Error when the series cannot be computed for this state (a
  // column outside the grid, no bed): before a run whose stop rule needs them.
  void check(const State& s) const;

  // The series as lsc-profiles' detect_steady names them: pressure_A,
  // pressure_B, the differences A - B over the middle layer and per slice
  // (pressure_excess, delta_p_1..3: a drift of 20-30 Pa in a difference
  // hides in the 15-55 Pa scatter of either side), band_width, and for
  // rods theta_x_A, theta_x_B.
  void add_to(SteadyState& s) const;

  std::vector<Scalar> time, pressure_A, pressure_B, band_width, theta_x_A, theta_x_B;
  std::array<std::vector<Scalar>, 3> slice_A, slice_B;  // per slice j, A and B

 private:
  struct Geometry {
    State st;
    Grid grid;
    std::unique_ptr<CoarseGrainer> cg;
    BedGeometry bed;
    Column A, Bm, Bp;
  };
  std::unique_ptr<Geometry> geometry(const State& statics, const Snapshot& s) const;

  SceneConfig cfg_;
  std::unique_ptr<Geometry> g_;
  std::map<std::string, std::size_t> added_;  // snapshots added per file
};

}  // namespace lsc
