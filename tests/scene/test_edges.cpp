// The programs at the edges (docs/reliability.md): outputs that are not
// regular files or are links, the scene file given as the output, the
// checkpoints and the log of an earlier run, runaway steps and intervals, a
// stop signal inside one long interval, and integers beyond range.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "libcommon/base/cli.hpp"
#include "libcommon/io/h5.hpp"
#include "tool_runs.hpp"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

const std::string bin = LSC_BIN_DIR;
const std::string kCell = " --set cell.size=[6,7,8] --count 150 ";

using test::at;
using test::file_bytes;
using test::last_stderr;
using test::sh;

void make_filled() { test::make_filled_once(kCell, "0.3"); }

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path());
  return found;
}

}  // namespace

// A device, a FIFO or a folder as the output is refused and left as it was
// (renaming the temporary onto /dev/null replaced the device node); a
// symbolic link is written through and stays a link.
TEST(Edges, OutputsThatAreNotRegularFilesAreRefusedAndLinksWrittenThrough) {
  const std::string dir = at("nodes");
  fs::create_directories(dir);
  const std::string fifo = dir + "/fifo.h5";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::vector<std::pair<std::string, std::string>> nodes = {{fifo, "a FIFO"}, {dir, "a folder"}};
  // A device node of our own (root only): /dev/null itself is not put at risk.
  const std::string dev = dir + "/null";
  if (::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) nodes.push_back({dev, "a character device"});
  for (const auto& [node, kind] : nodes) {
    for (const std::string& cmd : {bin + "/lsc-generate" + kCell + "-o " + node,
                                   bin + "/lsc-generate" + kCell + "-o " + dir + "/link_to_node.h5"}) {
      fs::remove(dir + "/link_to_node.h5");
      fs::create_symlink(node, dir + "/link_to_node.h5");
      EXPECT_EQ(sh(cmd), kExitUsage) << cmd;
      EXPECT_NE(last_stderr().find("is " + kind + ", not a regular file"), std::string::npos)
          << last_stderr();
      EXPECT_EQ(lines(last_stderr()), 1) << last_stderr();
    }
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  if (fs::exists(dev)) {
    EXPECT_TRUE(fs::is_character_file(dev));
  }
  // A link to a file (or to a path not yet there): the file is written, the link kept.
  const std::string real = dir + "/real.h5", link = dir + "/link.h5";
  { std::ofstream(real) << "old"; }
  fs::create_symlink("real.h5", link);
  fs::create_symlink("later.h5", dir + "/dangling.h5");
  ASSERT_EQ(sh(bin + "/lsc-generate" + kCell + "-o " + link), 0) << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-generate" + kCell + "-o " + dir + "/dangling.h5"), 0) << last_stderr();
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::is_symlink(dir + "/dangling.h5"));
  EXPECT_TRUE(h5::File::open(real).exists("particles"));
  EXPECT_TRUE(h5::File::open(dir + "/later.h5").exists("particles"));
  EXPECT_TRUE(temporaries(dir).empty()) << temporaries(dir)[0];
}

// --config sc.toml -o sc.toml replaced the scene with the output.
TEST(Edges, TheSceneFileIsAnInputOfEveryStage) {
  make_filled();
  const std::string scene = at("scene.toml");
  fs::copy_file(std::string(LSC_SOURCE_DIR) + "/pipelines/lsc.toml", scene,
                fs::copy_options::overwrite_existing);
  const std::string before = file_bytes(scene), cfg = " --config " + scene;
  const std::string none = at("none.h5");
  const std::vector<std::string> cmds = {
      bin + "/lsc-generate" + cfg + " -o " + scene,
      bin + "/lsc-fill -q -i " + at("particles.h5") + cfg + " -o " + scene,
      bin + "/lsc-shear -q -i " + at("filled.h5") + cfg + " -o " + scene,
      bin + "/lsc-coarsegrain --input " + none + cfg + " --output " + scene,
      bin + "/lsc-profiles --fields " + none + " --snapshots " + none + cfg + " -o " + scene,
      bin + "/lsc-profiles --fields " + none + " --snapshots " + none + cfg + " -o " + at("p.h5") +
          " --summary " + scene,
      bin + "/lsc-import --data " + none + cfg + " -o " + scene,
  };
  for (const std::string& cmd : cmds) {
    EXPECT_EQ(sh(cmd), kExitUsage) << cmd;
    EXPECT_NE(last_stderr().find("also an input (" + scene + ")"), std::string::npos) << cmd << "\n"
                                                                                      << last_stderr();
    EXPECT_EQ(file_bytes(scene), before) << cmd;
  }
}

// Checkpoints of an earlier run were deleted without a word by a run
// without --resume: now they are refused, and --fresh removes them.
TEST(Edges, CheckpointsOfAnEarlierRunAreKeptUnlessFresh) {
  make_filled();
  const std::string out = at("ck.h5"), partial = out + ".partial";
  const std::string shear = bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out +
                            " --end-time 0.05 --set shear.output_interval=0.05";
  fs::create_directories(partial);
  { std::ofstream(partial + "/seg_00000.h5") << "a checkpoint"; }
  EXPECT_EQ(sh(shear), kExitUsage);
  const std::string err = last_stderr();
  EXPECT_NE(err.find("1 checkpoint(s)"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_NE(err.find("--fresh"), std::string::npos) << err;
  EXPECT_EQ(lines(err), 1) << err;
  EXPECT_EQ(file_bytes(partial + "/seg_00000.h5"), "a checkpoint");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(sh(shear + " --fresh --resume"), kExitUsage);
  EXPECT_EQ(file_bytes(partial + "/seg_00000.h5"), "a checkpoint");
  ASSERT_EQ(sh(shear + " --fresh"), 0) << last_stderr();
  EXPECT_TRUE(h5::File::open(out).exists("final"));
  EXPECT_FALSE(fs::exists(partial));
}

// A failed rerun over a finished output overwrote its log: the log beside
// a file is the log of the run that made it; the failed run's is beside it.
TEST(Edges, TheLogBesideAnOutputIsTheLogOfItsRun) {
  make_filled();
  const std::string out = at("logged.h5");
  const std::string fill = bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + out;
  ASSERT_EQ(sh(fill), 0) << last_stderr();
  const std::string data = file_bytes(out), log = file_bytes(out + ".log");
  ASSERT_NE(log.find("lsc-fill"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + ".log.partial"));
  // Not settled within its time: fails, the output and its log stay.
  EXPECT_EQ(sh(fill + " --set fill.max_time=0.05 --set fill.min_time=0.01"), 1);
  EXPECT_NE(last_stderr().find("not settled"), std::string::npos) << last_stderr();
  EXPECT_EQ(file_bytes(out), data);
  EXPECT_EQ(file_bytes(out + ".log"), log);
  EXPECT_NE(file_bytes(out + ".log.partial").find("0.05 s at most"), std::string::npos)
      << file_bytes(out + ".log.partial");
  // A rerun that succeeds replaces both.
  ASSERT_EQ(sh(fill + " --set fill.kinetic_tolerance=1e-4"), 0) << last_stderr();
  EXPECT_NE(file_bytes(out + ".log"), log);
  EXPECT_NE(file_bytes(out + ".log").find("(tolerance 0.0001)"), std::string::npos)
      << file_bytes(out + ".log");
  EXPECT_FALSE(fs::exists(out + ".log.partial"));
}

// A step or an interval that would run for ever (one log line per step,
// 365 MB in 40 s) or overflow the step count is refused at once, naming it.
TEST(Edges, RunawayStepsAndIntervalsAreRefusedByName) {
  make_filled();
  const std::string out = at("runaway.h5");
  const std::string fill = "timeout 60 " + bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + out;
  const std::string shear = "timeout 60 " + bin + "/lsc-shear -q -i " + at("filled.h5") + " -o " + out;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {fill + " --dt 1e-300", "fill.max_time = 5 s is 5e+300 steps"},
      {fill + " --set run.steps_per_contact=1e300", "fill.max_time = 5 s is"},
      {fill + " --set fill.check_interval=10",
       "fill.check_interval must not exceed fill.max_time = 5 s (got 10)"},
      {shear + " --dt 1e-300 --end-time 1", "shear.end_time = 1 s is"},
      {shear + " --end-time 1e300", "shear.end_time = 1e+300 s is"},
      {shear + " --set shear.output_interval=1e16", "shear.output_interval = 1e+16 s is"},
      {shear + " --set shear.checkpoint_interval=1e300", "shear.checkpoint_interval = 1e+300 s is"},
      {shear + " --set run.thermo_interval=1e300", "run.thermo_interval = 1e+300 s is"},
  };
  for (const auto& [cmd, word] : cases) {
    EXPECT_EQ(sh(cmd), kExitUsage) << cmd;
    EXPECT_NE(last_stderr().find(word), std::string::npos) << cmd << "\n" << last_stderr();
    EXPECT_EQ(lines(last_stderr()), 1) << last_stderr();
    EXPECT_FALSE(fs::exists(out)) << cmd;
    EXPECT_FALSE(fs::exists(out + ".log")) << cmd;
  }
}

// A stop signal inside one long interval (fill.check_interval = max_time:
// the whole fill is one interval) stops the run at once, not at its end.
TEST(Edges, AStopSignalEndsALongIntervalAtOnce) {
  make_filled();
  const std::string out = at("long.h5"), err_file = at("long_err.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    if (!std::freopen(err_file.c_str(), "w", stderr)) _exit(126);
    execl((bin + "/lsc-fill").c_str(), "lsc-fill", "-q", "-i", at("particles.h5").c_str(), "-o", out.c_str(),
          "--set", "fill.max_time=1000", "--set", "fill.check_interval=1000", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto sent = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_LT(waited, 10.0);  // the interval is ~1e8 steps: hours
  const std::string err = file_bytes(err_file);
  EXPECT_NE(err.find("lsc-fill: stopped: fill: stopped by signal 15"), std::string::npos) << err;
  EXPECT_EQ(err.find("error"), std::string::npos) << err;  // a stop asked for is not an error
  EXPECT_FALSE(fs::exists(out));
}

// In a batch job's log (stderr not a terminal): a progress line with the
// ETA at each tenth of the run, lines prefixed with case/seed/file rather
// than the whole path, and the fill's log ending with the settled state.
TEST(Edges, BatchLogsShowProgressAndTheSettledState) {
  make_filled();
  const std::string dir = at("case/seed1");
  fs::create_directories(dir);
  ASSERT_EQ(sh(bin + "/lsc-fill -i " + at("particles.h5") + " -o " + dir + "/filled.h5"), 0) << last_stderr();
  const std::string fill = last_stderr();
  EXPECT_NE(fill.find("\nlsc-fill case/seed1/filled.h5: t = "), std::string::npos) << fill;
  EXPECT_NE(fill.find("\ncase/seed1/filled.h5| "), std::string::npos) << fill;
  std::istringstream rows(fill);  // no line starts with the whole path
  for (std::string row; std::getline(rows, row);)
    EXPECT_TRUE(row.rfind("case/seed1/filled.h5| ", 0) == 0 || row.rfind("lsc-fill", 0) == 0) << row;
  const std::string log = file_bytes(dir + "/filled.h5.log");
  EXPECT_NE(log.find("\n# settled at t = "), std::string::npos) << log;
  EXPECT_NE(log.find("m, E_kin / (N m g <d>) = "), std::string::npos) << log;
  ASSERT_EQ(sh(bin + "/lsc-shear -i " + dir + "/filled.h5 -o " + dir + "/sheared.h5 --end-time 0.3"), 0)
      << last_stderr();
  const std::string shear = last_stderr();
  int eta = 0;
  for (std::size_t p = shear.find("ETA "); p != std::string::npos; p = shear.find("ETA ", p + 1)) ++eta;
  EXPECT_GE(eta, 9) << shear;  // every tenth of 0.3 s, and the last
  EXPECT_LE(eta, 12) << shear;
}

// CLI11 turned 2^63 and above into 2^63 - 1 without a word (three seeds,
// one fill): integers on flags are range-checked as --set does.
TEST(Edges, IntegersOutOfRangeOnFlagsAreRefused) {
  const std::string out = at("seeded.h5");
  const std::string gen = bin + "/lsc-generate --set cell.size=[6,7,8] -o " + out;
  for (const std::string flag :
       {"--seed 9223372036854775808", "--seed 18446744073709551615", "--seed 99999999999999999999999",
        "--count 99999999999999999999", "--aspect-ratio 9223372036854775808", "--seed 12abc", "--seed -",
        "--count 1e3"}) {
    EXPECT_EQ(sh(gen + " " + flag), kExitUsage) << flag;
    EXPECT_EQ(lines(last_stderr()), 1) << flag << "\n" << last_stderr();
    EXPECT_NE(last_stderr().find(flag + ": "), std::string::npos) << last_stderr();
    EXPECT_FALSE(fs::exists(out)) << flag;
  }
  ASSERT_EQ(sh(gen + " --count 150 --seed 9223372036854775807"), 0) << last_stderr();
  EXPECT_EQ(h5::File::open(out).open_group("particles").attr_int("seed"), 9223372036854775807LL);
}

// An unknown flag: one line with the program and the nearest flag, not
// CLI11's two; -i/-o wherever --input/--output are.
TEST(Edges, UnknownFlagsNameTheNearestAndShortFlagsWorkEverywhere) {
  EXPECT_EQ(sh(bin + "/lsc-shear --end-tim 5"), kExitUsage);
  EXPECT_EQ(last_stderr(),
            "lsc-shear: error: --end-tim is not a flag of lsc-shear; did you mean --end-time? (--help lists "
            "them)\n");
  EXPECT_EQ(sh(bin + "/lsc-coarsegrain --inptu x.h5 --output y.h5"), kExitUsage);
  EXPECT_NE(last_stderr().find("did you mean --input?"), std::string::npos) << last_stderr();
  EXPECT_EQ(sh(bin + "/lsc-coarsegrain -i " + at("none.h5") + " -o " + at("f.h5")), 1);
  EXPECT_NE(last_stderr().find("none.h5: no such file"), std::string::npos) << last_stderr();
  EXPECT_EQ(sh(bin + "/lsc-dump -i " + at("none.h5") + " --data " + at("d.data")), 1);
  EXPECT_NE(last_stderr().find("none.h5: no such file"), std::string::npos) << last_stderr();
}

// lsc-validate's --help shows defaults for the collision; it runs on them.
TEST(Edges, ValidateRunsOnTheDefaultsItShows) {
  ASSERT_EQ(sh(bin + "/lsc-validate collision --help > " + at("help.txt")), 0);
  EXPECT_NE(file_bytes(at("help.txt")).find("0.0025"), std::string::npos) << file_bytes(at("help.txt"));
  ASSERT_EQ(sh(bin + "/lsc-validate collision > " + at("collision.json")), 0) << last_stderr();
  EXPECT_NE(file_bytes(at("collision.json")).find("\"restitution\": 0."), std::string::npos)
      << file_bytes(at("collision.json"));
  // The linear law: elastic, its contact time is pi sqrt(m* / k_n).
  ASSERT_EQ(sh(bin + "/lsc-validate collision --law linear --stiffness 4000 --restitution 1 --dt 1e-7 > " +
               at("linear.json")),
            0)
      << last_stderr();
  const std::string j = file_bytes(at("linear.json"));
  const auto at_tc = j.find("\"contact_time\": ");
  ASSERT_NE(at_tc, std::string::npos) << j;
  const double m_star = 0.5 * 850 * 4.0 / 3.0 * M_PI * std::pow(2.5e-3, 3);
  EXPECT_NEAR(std::stod(j.substr(at_tc + 16)) / (M_PI * std::sqrt(m_star / 4000)), 1.0, 1e-4) << j;
  // Another law's parameter is refused, not ignored.
  EXPECT_EQ(sh(bin + "/lsc-validate collision --law linear --youngs 1e6"), kExitUsage);
  EXPECT_NE(last_stderr().find("--youngs is a parameter of the hertz_mindlin law"), std::string::npos)
      << last_stderr();
  EXPECT_EQ(sh(bin + "/lsc-validate collision --stiffness 100"), kExitUsage);
}
