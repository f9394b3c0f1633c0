// libFuzzer target: the scene parser (TOML -> SceneConfig, with its checks).
// Any input must give a SceneConfig or an lsc::Error/UsageError, never a
// crash, a hang or undefined behaviour (built with ASan and UBSan).
#include <cstddef>
#include <cstdint>
#include <string>

#include "libcommon/scene/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    lsc::SceneConfig c = lsc::parse_config(text, "fuzz.toml");
    c.validate(true);  // the checks every stage runs, the step bound included
    (void)lsc::config_differences(c, lsc::default_config());
  } catch (const lsc::Error&) {
  }
  return 0;
}
