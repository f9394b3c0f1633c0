// The scene's settings: pipelines/lsc.toml lists every one at its built-in
// value, and a --set value that is not of its setting's type is refused
// naming the setting and the type.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "libcommon/base/cli.hpp"
#include "libcommon/scene/config.hpp"

using namespace lsc;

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
               {"coarsegrain.window", "[1,", "takes an array of numbers"},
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
