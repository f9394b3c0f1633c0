// The A/B series that lsc-shear's stop rule watches (ShearMonitor) against
// those lsc-coarsegrain and lsc-profiles write for the same run, and the
// stop rule of lsc-shear waiting for them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "libcommon/analysis/shear_monitor.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "tool_runs.hpp"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

const std::string bin = LSC_BIN_DIR;
// Rods of AR 2 in a small cell; A at the split, B at -+15 mm, columns of 8 mm,
// the wide B at 20-28 mm.
const std::string kScene =
    " --set cell.size=[6,7,8] --count 90 --aspect-ratio 2 --set profiles.position_b=0.015"
    " --set profiles.column_width=0.008 --set profiles.wide_b=[0.02,0.028] ";

using test::at;
using test::last_stderr;
using test::sh;

void make_filled() { test::make_filled_once(kScene, "0.4"); }

// Equal element by element, NaN equal to NaN.
void expect_same(const std::vector<Scalar>& a, const std::vector<Scalar>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  int finite = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::isnan(a[k]) && std::isnan(b[k])) continue;
    EXPECT_EQ(a[k], b[k]) << what << " snapshot " << k;
    ++finite;
  }
  EXPECT_GT(finite, int(a.size()) / 2) << what << ": mostly NaN";
}

}  // namespace

TEST(ShearMonitor, SeriesEqualThoseOfTheCoarseGrainingAndProfiles) {
  make_filled();
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + at("sheared.h5") +
               " --end-time 0.6 --set shear.output_interval=0.05"),
            0)
      << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-coarsegrain --input " + at("sheared.h5") + " --output " + at("fields.h5") +
               " --window 0.3 0.6"),
            0)
      << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-profiles --fields " + at("fields.h5") + " --snapshots " + at("sheared.h5") +
               " -o " + at("profiles.h5") + " --voronoi-snapshots 0"),
            0)
      << last_stderr();
  const h5::File f = open_checked(at("sheared.h5"), "snapshots");
  ShearMonitor m(parse_config(read_provenance(f).config_toml, "sheared.h5"));
  m.add_file(at("sheared.h5"));
  m.add_file(at("sheared.h5"));  // nothing new: nothing added twice
  const h5::File p = open_checked(at("profiles.h5"), "profiles");
  expect_same(m.time, p.read_f64("time_series/time"), "time");
  expect_same(m.pressure_A, p.read_f64("time_series/pressure_A"), "pressure_A");
  expect_same(m.pressure_B, p.read_f64("time_series/pressure_B"), "pressure_B");
  expect_same(m.band_width, p.read_f64("time_series/band_width"), "band_width");
  expect_same(m.theta_x_A, p.read_f64("time_series/theta_x_A"), "theta_x_A");
  expect_same(m.theta_x_B, p.read_f64("time_series/theta_x_B"), "theta_x_B");
  for (const char* q : {"A", "B"}) {
    const std::vector<Scalar> sl = p.read_flat_f64(std::string("time_series/slice_pressure_") + q);
    for (int j = 0; j < 3; ++j) {
      std::vector<Scalar> col;
      for (std::size_t k = std::size_t(j); k < sl.size(); k += 3) col.push_back(sl[k]);
      expect_same(q[0] == 'A' ? m.slice_A[j] : m.slice_B[j], col, std::string("slice pressure ") + q);
    }
  }
}

// With shear.stop_steady_strain, lsc-shear stops once the per-step series
// and the A/B series have all been steady for that strain; /final records
// which series it watched and when they were all steady.
TEST(ShearMonitor, StopRuleWaitsForThePositionSeries) {
  make_filled();
  const std::string out = at("stop.h5");
  ASSERT_EQ(sh(bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out +
               " --end-time 4 --set shear.checkpoint_interval=0.1 --set shear.output_interval=0.025"
               " --set shear.stop_steady_strain=0.5"),
            0)
      << last_stderr();
  const h5::File f = open_checked(out, "snapshots");
  const h5::Group fin = f.open_group("final");
  EXPECT_EQ(
      fin.attr_string("steady_series"),
      "kinetic_energy,contacts,wall_shear_force,pressure_A,pressure_B,pressure_excess,delta_p_1,delta_p_2,"
      "delta_p_3,band_width,theta_x_A,theta_x_B");
  ASSERT_TRUE(fin.has_attr("steady_from")) << "not stopped by the rule within 4 s";
  const Scalar steady = fin.attr_double("steady_from");
  // The same rule on the recorded run: per-step series, then the monitor's.
  SteadyState s = steady_state_of(SnapshotReader(f).series());
  const Scalar per_step = s.steady_from;
  ShearMonitor m(parse_config(read_provenance(f).config_toml, out));
  m.add_file(out);
  m.add_to(s);
  EXPECT_EQ(s.steady_from, steady);
  EXPECT_GE(steady, per_step);
  const SceneConfig c = parse_config(read_provenance(f).config_toml, out);
  const Scalar strain = 0.5 * c.wall_diameter / c.shear_speed;
  // (Not necessarily at the first checkpoint after: the steady time of a
  // series can move as it grows.)
  EXPECT_GE(c.end_time - steady, strain - 1e-9);
  EXPECT_LT(c.end_time, 4);
}
