// The scene's settings: pipelines/lsc.toml lists every one at its built-in
// value, and a --set value that is not of its setting's type is refused
// naming the setting and the type.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "libcommon/base/cli.hpp"
#include "libcommon/scene/config.hpp"

using namespace lsc;

namespace {
// The UsageError message f throws, or "(accepted)".
template <class F>
std::string usage_message(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return std::string(e.what());
  }
  return std::string("(accepted)");
}
}  // namespace

// The file documents the defaults: a setting missing there (stop_steady_strain,
// column_width were) cannot be found by reading it.
TEST(Config, TheSceneFileListsEverySettingAtItsBuiltInValue) {
  const std::string path = std::string(LSC_SOURCE_DIR) + "/pipelines/lsc.toml";
  EXPECT_EQ(load_config(path).to_toml(), default_config().to_toml());
  std::ifstream in(path);
  std::string section, line;
  std::set<std::string> listed;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.front() == '[') section = line.substr(1, line.find(']') - 1);
    const auto eq = line.find(" = ");
    if (!line.empty() && line.front() != '#' && line.front() != '[' && eq != std::string::npos)
      listed.insert(section + "." + line.substr(0, line.find_first_of(" =")));
  }
  std::istringstream builtin(default_config().to_toml());
  int n = 0;
  while (std::getline(builtin, line)) {
    if (line.size() > 2 && line.front() == '[') section = line.substr(1, line.size() - 2);
    if (line.find(" = ") == std::string::npos) continue;
    ++n;
    const std::string key = section + "." + line.substr(0, line.find(' '));
    EXPECT_TRUE(listed.count(key)) << key << " is not in pipelines/lsc.toml";
  }
  EXPECT_GT(n, 40);
}

TEST(Config, ABadSetValueNamesTheSettingAndItsType) {
  const struct {
    const char *key, *value, *kind;
  } cases[] = {{"shear.end_time", "abc", "takes a number (now 500.0)"},
               {"particles.count", "1.5.3", "takes an integer (now 4500)"},
               {"coarsegrain.window", "[1,", "takes [begin, end] or \"run\""},
               {"shear.end_time", "1 2", "takes a number"}};
  for (const auto& k : cases) {
    SceneConfig c = default_config();
    try {
      set_value(c, k.key, k.value);
      ADD_FAILURE() << k.key << "=" << k.value << " accepted";
    } catch (const UsageError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(std::string("--set ") + k.key + "=" + k.value + ": ", 0), 0u) << m;
      EXPECT_NE(m.find(k.kind), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      EXPECT_EQ(m.find(":1:"), std::string::npos) << m;  // no parser line numbers
    }
    EXPECT_EQ(c.to_toml(), default_config().to_toml());  // a refused value changes nothing
  }
}

TEST(Config, AWindowFromTheRunRoundTripsAndAFixedOneMustLieInTheRun) {
  SceneConfig c = parse_config("[coarsegrain]\nwindow = \"run\"\n", "test");
  EXPECT_TRUE(c.window_from_run);
  EXPECT_NE(c.to_toml().find("window = \"run\"\n"), std::string::npos) << c.to_toml();
  EXPECT_TRUE(parse_config(c.to_toml(), "round trip").window_from_run);
  EXPECT_THROW(parse_config("[coarsegrain]\nwindow = \"steady\"\n", "test"), UsageError);
  set_value(c, "coarsegrain.window", "[1.0, 2.0]");  // back to numbers, and to "run" as a bare word
  EXPECT_FALSE(c.window_from_run);
  EXPECT_EQ(c.window_begin, 1.0);
  set_value(c, "coarsegrain.window", "run");
  EXPECT_TRUE(c.window_from_run);
  // A fixed window after the end of the run is refused (by the analysis
  // stages), with the run's span; "run" is not.
  SceneConfig d = default_config();
  set_value(d, "shear.end_time", "100.0");
  try {
    check_window_in_run(d);
    ADD_FAILURE() << "a window [400, 500] s in a run of 100 s was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the run (0-100 s"), std::string::npos) << e.what();
  }
  set_value(d, "coarsegrain.window", "run");
  EXPECT_NO_THROW(check_window_in_run(d));
}

TEST(Config, EachStageTakesItsOwnSectionsOfTheScene) {
  SceneConfig stored = default_config(), scene = default_config();
  set_value(stored, "particles.count", "123");
  set_value(scene, "particles.count", "999");
  set_value(scene, "material.friction", "0.8");
  set_value(scene, "coarsegrain.window", "[1.0, 2.0]");
  set_value(scene, "shear.end_time", "3.0");
  set_value(scene, "run.threads", "7");
  const SceneConfig fill = take_stage_settings(Stage::fill, stored, scene);
  EXPECT_EQ(fill.count, 123);                 // fixed by the particles
  EXPECT_EQ(fill.material.friction, 0.8);     // the fill's
  EXPECT_EQ(fill.window_begin, 400);          // not the fill's: as stored
  EXPECT_EQ(fill.end_time, stored.end_time);  // not the fill's
  const SceneConfig cg = take_stage_settings(Stage::coarsegrain, stored, scene);
  EXPECT_EQ(cg.window_begin, 1.0);
  EXPECT_EQ(cg.material.friction, stored.material.friction);
  EXPECT_EQ(take_stage_settings(Stage::shear, stored, scene).end_time, 3.0);
  // Stamps: what decides a stage's output, never the thread count.
  const std::string sf = stage_stamp(Stage::fill, scene), ss = stage_stamp(Stage::shear, scene);
  EXPECT_NE(sf.find("material.friction = 0.80"), std::string::npos) << sf;
  EXPECT_EQ(sf.find("shear.end_time"), std::string::npos) << sf;
  EXPECT_EQ(sf.find("run.threads"), std::string::npos) << sf;
  EXPECT_EQ(sf.find("particles."), std::string::npos) << sf;
  EXPECT_NE(stage_stamp(Stage::generate, scene).find("particles.count = 999\n"), std::string::npos)
      << stage_stamp(Stage::generate, scene);
  EXPECT_EQ(stage_stamp(Stage::generate, scene).find("material."), std::string::npos);
  EXPECT_NE(ss.find("shear.end_time = 3.0\n"), std::string::npos) << ss;
  EXPECT_EQ(ss.find("coarsegrain."), std::string::npos)
      << ss;  // no stop rule: the analysis is not the shear's
  set_value(scene, "shear.stop_steady_strain", "300.0");
  EXPECT_NE(stage_stamp(Stage::shear, scene).find("coarsegrain.window"), std::string::npos);
  EXPECT_EQ(stage_stamp(Stage::coarsegrain, scene),
            "coarsegrain.cell_size = 0.0\ncoarsegrain.method = 'exact'\n"
            "coarsegrain.kernel_radius = 0.0\ncoarsegrain.branch = 'body'\n"
            "coarsegrain.window = [1.0, 2.0]\n");
}

// Each contact law reads its own material keys: a scene of one law lists
// only its keys, refuses the other law's, and a --set of material.law
// switches the keys with it.
TEST(Config, EachContactLawTakesOnlyItsOwnMaterialKeys) {
  const SceneConfig lin =
      parse_config("[material]\nlaw = \"linear\"\nstiffness = 2500.0\nrestitution = 0.7\n", "t");
  EXPECT_EQ(lin.material.law, ContactLaw::linear);
  EXPECT_EQ(lin.material.stiffness, 2500.0);
  EXPECT_EQ(lin.material.restitution, 0.7);
  const std::string toml = lin.to_toml();
  EXPECT_NE(toml.find("law = 'linear'"), std::string::npos) << toml;
  EXPECT_NE(toml.find("stiffness = 2500"), std::string::npos) << toml;
  EXPECT_EQ(toml.find("youngs"), std::string::npos) << toml;
  EXPECT_EQ(toml.find("damping = "), std::string::npos) << toml;
  EXPECT_EQ(parse_config(toml, "round trip").to_toml(), toml);
  const std::string hertz = default_config().to_toml();
  EXPECT_EQ(hertz.find("stiffness"), std::string::npos);
  EXPECT_NE(hertz.find("law = 'hertz_mindlin'"), std::string::npos);

  // The other law's keys are refused, naming the key and both laws.
  const std::string mixed =
      usage_message([] { parse_config("[material]\nlaw = \"linear\"\nyoungs = 1e6\n", "s.toml"); });
  EXPECT_NE(mixed.find("s.toml: material.youngs: a parameter of material.law = \"hertz_mindlin\""),
            std::string::npos)
      << mixed;
  EXPECT_NE(
      usage_message([] { parse_config("[material]\nlaw = \"hooke\"\n", "s"); }).find("not a contact law"),
      std::string::npos);
  SceneConfig c = default_config();
  EXPECT_NE(usage_message([&] { set_value(c, "material.stiffness", "100"); }).find("set material.law first"),
            std::string::npos);
  EXPECT_NE(usage_message([&] { set_value(c, "material.restitution", "1.5"); }).find("material.law"),
            std::string::npos);
  // Switching the law drops the old law's keys and takes the new law's defaults.
  set_value(c, "material.law", "linear");
  set_value(c, "material.stiffness", "100");
  EXPECT_EQ(c.material.law, ContactLaw::linear);
  EXPECT_EQ(c.material.stiffness, 100.0);
  EXPECT_EQ(c.to_toml().find("youngs"), std::string::npos);
  EXPECT_NE(usage_message([&] { set_value(c, "material.restitution", "1.5"); }).find("material.restitution"),
            std::string::npos);
  // The differences between the two laws' scenes are listed by key.
  const std::vector<std::string> d = config_differences(default_config(), c);
  auto listed = [&](const std::string& s) {
    return std::any_of(d.begin(), d.end(), [&](const std::string& x) { return x.rfind(s, 0) == 0; });
  };
  EXPECT_TRUE(listed("material.law = 'hertz_mindlin' -> 'linear'"));
  EXPECT_TRUE(listed("material.youngs = 10000000"));
  EXPECT_TRUE(listed("material.stiffness = (none) -> 100"));
  EXPECT_FALSE(listed("material.density"));
}

// particles.shape names the template; the registry refuses what it cannot
// build, and the smallest sphere of the scene is the template's.
TEST(Config, TheParticlesShapeNamesATemplateOfTheRegistry) {
  SceneConfig c = default_config();
  EXPECT_EQ(c.particle().shape, "chain");
  set_value(c, "particles.aspect_ratio", "8");
  EXPECT_EQ(c.particle().offsets.size(), 8u);
  EXPECT_NEAR(min_sphere_radius(c), 0.5 * c.mean_diameter * (1 - c.spread) / 2, 1e-15);  // 8^(1/3) = 2
  EXPECT_THROW(set_value(c, "particles.shape", "sphere"), UsageError);                   // with AR 8
  set_value(c, "particles.aspect_ratio", "1");
  set_value(c, "particles.shape", "sphere");
  EXPECT_FALSE(c.particle().elongated());
  try {
    set_value(c, "particles.shape", "cube");
    FAIL() << "an unknown shape was taken";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("particles.shape = \"cube\": not a shape"), std::string::npos)
        << e.what();
  }
}

// The settings table's "fixed by" column: a stage may change what it and
// the later stages fix, and refuses what an earlier stage fixed.
TEST(Config, AStageRefusesExactlyWhatAnEarlierStageFixed) {
  const std::vector<std::pair<std::string, std::string>> changes{{"particles.count", "10"},
                                                                 {"particles.shape", "sphere"},
                                                                 {"cell.size", "[6, 7, 9]"},
                                                                 {"cell.wall_diameter", "0.009"},
                                                                 {"fill.min_time", "0.5"},
                                                                 {"cell.shear_speed", "0.02"},
                                                                 {"material.friction", "0.8"},
                                                                 {"material.law", "linear"},
                                                                 {"wall_material.friction", "0.8"},
                                                                 {"run.skin", "0.3"},
                                                                 {"shear.end_time", "9.0"},
                                                                 {"coarsegrain.method", "lucy"},
                                                                 {"coarsegrain.window", "run"},
                                                                 {"profiles.position_a", "0.001"},
                                                                 {"run.threads", "3"}};
  // The first stage that may no longer change each setting (5: none).
  const std::vector<int> refused_from{1, 1, 2, 2, 2, 3, 3, 3, 3, 3, 3, 4, 5, 5, 5};
  const Stage stages[] = {Stage::generate, Stage::fill, Stage::shear, Stage::coarsegrain, Stage::profiles};
  for (std::size_t k = 0; k < changes.size(); ++k) {
    SceneConfig changed = default_config();
    set_value(changed, changes[k].first, changes[k].second);
    for (int s = 0; s < 5; ++s) {
      bool refused = false;
      try {
        refuse_fixed(default_config(), changed, stages[s], "in.h5", "advice");
      } catch (const UsageError& e) {
        refused = true;
        EXPECT_NE(std::string(e.what()).find(changes[k].first + " = "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("fixed by in.h5; advice"), std::string::npos) << e.what();
      }
      EXPECT_EQ(refused, s >= refused_from[k]) << changes[k].first << " at stage " << s;
    }
  }
}

// The walls take the particles' material but for the keys [wall_material]
// gives: in the scene or by --set, only keys a wall may differ in and of
// the scene's law, checked as the particles' are; a stage takes the
// scene's section whole, and the walls' pair enters the step bound.
TEST(Config, TheWallsTakeTheParticlesMaterialButWhatWallMaterialGives) {
  const SceneConfig c = parse_config("[material]\nfriction = 0.3\n[wall_material]\nfriction = 0.7\n", "t");
  EXPECT_EQ(c.material.friction, 0.3);
  EXPECT_EQ(c.walls().friction, 0.7);
  EXPECT_EQ(c.walls().youngs, c.material.youngs);
  EXPECT_TRUE(walls_differ(c.material, c.walls()));
  EXPECT_EQ(parse_config(c.to_toml(), "round trip").to_toml(), c.to_toml());
  EXPECT_NE(c.to_toml().find("[wall_material]\nfriction = "), std::string::npos) << c.to_toml();

  SceneConfig d = default_config();
  EXPECT_FALSE(walls_differ(d.material, d.walls()));
  EXPECT_EQ(d.to_toml().find("wall_material"), std::string::npos);
  set_value(d, "material.friction", "0.2");  // the walls follow
  EXPECT_EQ(d.walls().friction, 0.2);
  set_value(d, "wall_material.youngs", "2e7");
  set_value(d, "wall_material.youngs", "3e7");
  set_value(d, "wall_material.damping", "0.0");
  EXPECT_EQ(d.walls().youngs, 3e7);
  EXPECT_EQ(d.walls().damping, 0.0);
  EXPECT_EQ(d.material.youngs, 10e6);
  EXPECT_EQ(d.walls().friction, 0.2);

  for (const char* bad : {"[wall_material]\ndensity = 900.0\n", "[wall_material]\nlaw = \"linear\"\n"})
    EXPECT_NE(usage_message([&] { parse_config(bad, "s"); }).find("is not a known setting"),
              std::string::npos)
        << bad;
  EXPECT_NE(usage_message([] {
              parse_config("[wall_material]\nstiffness = 9.0\n", "s");
            }).find("wall_material.stiffness: a parameter of material.law = \"linear\""),
            std::string::npos);
  EXPECT_NE(usage_message([] {
              parse_config("[wall_material]\nfriction = -1.0\n", "s");
            }).find("wall_material.friction"),
            std::string::npos);
  EXPECT_NE(
      usage_message([&] { set_value(d, "wall_material.poisson", "0.7"); }).find("wall_material.poisson"),
      std::string::npos);

  // A stage takes the scene's [wall_material] whole: a key it drops is the particles' again.
  const SceneConfig fill = take_stage_settings(Stage::fill, d, default_config());
  EXPECT_FALSE(walls_differ(fill.material, fill.walls()));
  EXPECT_NE(stage_stamp(Stage::shear, d).find("wall_material.youngs = 30000000"), std::string::npos)
      << stage_stamp(Stage::shear, d);
  // A wall key spelled out at the particles' value is no difference and no stamp.
  const SceneConfig same = parse_config("[material]\nfriction = 0.3\n[wall_material]\nfriction = 0.3\n", "t");
  EXPECT_EQ(stage_stamp(Stage::shear, same),
            stage_stamp(Stage::shear, parse_config("[material]\nfriction = 0.3\n", "t")));
  EXPECT_TRUE(config_differences(same, parse_config("[material]\nfriction = 0.3\n", "t")).empty());
  // ... but a stage keeps it: a later --mu (set after the scene) leaves the walls' value.
  SceneConfig shear = take_stage_settings(Stage::shear, default_config(), same);
  set_value(shear, "material.friction", "0.1");
  EXPECT_EQ(shear.walls().friction, 0.3);
}

// Stiffer walls bound the step at the particle on a wall sphere, and set
// the default step where their impact is the shorter one.
TEST(Config, StifferWallsBoundTheStepAndShortenTheDefault) {
  SceneConfig stiff = default_config();
  const SceneStepBound before = scene_step_bound(stiff, step_radii(stiff));
  set_value(stiff, "wall_material.youngs", "1e9");
  const SceneStepBound after = scene_step_bound(stiff, step_radii(stiff));
  EXPECT_LT(after.bound.dt, before.bound.dt);
  EXPECT_EQ(after.pair, "smallest particle on a wall sphere");

  // ... and its default step: the Hertz time of the smallest particle's impact
  // on a wall sphere (E* of both, paper Eq. 3; the wall of infinite mass;
  // Hertz: t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5)), computed here directly.
  const StepRadii r = step_radii(stiff);
  const Material p = stiff.material, w = stiff.walls();
  const Scalar e_star = 1 / ((1 - p.poisson * p.poisson) / p.youngs + (1 - w.poisson * w.poisson) / w.youngs);
  const Scalar m = p.density * 4.0 / 3.0 * kPi * std::pow(r.smallest, 3), v = stiff.step_rule.reference_speed;
  const Scalar r_star = r.smallest * r.wall / (r.smallest + r.wall);
  const Scalar t_wall = 2.868 * std::pow(m * m / (r_star * e_star * e_star * v), 0.2);
  const Scalar dt = plan_time_step(stiff, r).dt;
  EXPECT_NEAR(dt, t_wall / steps_per_contact(stiff), 1e-3 * dt);
  EXPECT_LT(dt, plan_time_step(default_config(), r).dt);
  // Walls of the particles' material leave the particles' rule.
  EXPECT_EQ(plan_time_step(default_config(), r).dt,
            default_time_step(r.smallest, p, {v, steps_per_contact(stiff)}));
}

// A file made before run.precision existed ran in double: its stored
// configuration lacks the key and reads as "double", where a scene file
// without it takes today's default.
namespace {
// `text` less its lines that set one of `keys` (a file made before them).
std::string without_keys(const std::string& text, const std::vector<std::string>& keys) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (std::none_of(keys.begin(), keys.end(),
                     [&](const std::string& k) { return line.rfind(k + " = ", 0) == 0; }))
      out += line + "\n";
  return out;
}
}  // namespace

TEST(Config, AStoredConfigWithoutPrecisionRanInDouble) {
  const std::string text = default_config().to_toml();
  const std::string old = without_keys(text, {"precision"});
  ASSERT_NE(old, text);
  EXPECT_EQ(parse_stored_config(old, "old file").precision, "double");
  EXPECT_EQ(parse_config(old, "scene").precision, "mixed");
  EXPECT_EQ(parse_stored_config(text, "new file").precision, "mixed");
}

// So did the wall and the overlap guard of files made before their keys:
// a stored configuration lacking them reads what ran then.
TEST(Config, AStoredConfigWithoutTheWallAndGuardKeysReadsTheirOldValues) {
  const std::string text = default_config().to_toml();
  const std::string old = without_keys(text, {"wall_lattice", "split_row_density", "max_overlap"});
  const SceneConfig was = parse_stored_config(old, "old file"), now = parse_stored_config(text, "new file");
  EXPECT_EQ(was.wall_lattice, "square");
  EXPECT_EQ(was.split_row_density, 1);
  EXPECT_EQ(was.max_overlap, 0.5);
  EXPECT_EQ(now.wall_lattice, "triangular");
  EXPECT_EQ(now.split_row_density, 3);
  EXPECT_EQ(now.max_overlap, 0.25);
}

// run.steps_per_contact = 0 (the default) takes the shape's: 15 for
// spheres, 10 for chains; a value given is used for every shape.
TEST(Config, TheDefaultStepsPerContactAreTheShapes) {
  SceneConfig c = default_config();
  EXPECT_EQ(steps_per_contact(c), 15);
  set_value(c, "particles.aspect_ratio", "5");
  EXPECT_EQ(steps_per_contact(c), 10);
  set_value(c, "particles.aspect_ratio", "1");
  set_value(c, "particles.shape", "\"sphere\"");
  EXPECT_EQ(steps_per_contact(c), 15);
  set_value(c, "run.steps_per_contact", "25");
  EXPECT_EQ(steps_per_contact(c), 25);
  // The rule's step follows: t_c of the smallest spheres over those steps.
  SceneConfig rods = default_config();
  set_value(rods, "particles.aspect_ratio", "5");
  const StepRadii r = step_radii(rods);
  EXPECT_NEAR(plan_time_step(rods, r).dt, default_time_step(r.smallest, rods.material, {1.0, 10.0}), 1e-15);
  EXPECT_THROW(set_value(c, "run.steps_per_contact", "3"), UsageError);
  EXPECT_THROW(set_value(c, "run.steps_per_contact", "-1"), UsageError);
}
