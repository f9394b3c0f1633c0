// The scene configuration (pipelines/lsc.toml): one struct with the SPEC's
// defaults, read from TOML text, overridable value by value, and written
// back as TOML into every output file.
#pragma once
#include <string>

#include "libcommon/material.hpp"

namespace lsc {

struct SceneConfig {
  // [cell]
  Scalar wall_diameter = 8.55e-3;
  Vec3 size{25, 25, 20};  // in wall diameters
  Scalar shear_speed = 0.038;
  // [particles]
  int count = 4500;
  Scalar mean_diameter = 7.6e-3;
  Scalar spread = 0.2;
  int aspect_ratio = 1;
  int64_t seed = 1;
  // [material]
  Material material;
  // [run]
  Scalar gravity = 9.81;
  Scalar dt = 0;
  TimeStepRule step_rule;
  Scalar skin = 0.2;
  int threads = 0;
  // [fill]
  Scalar fill_max_time = 5.0, fill_min_time = 0.2, fill_kinetic_tolerance = 1e-5,
         fill_check_interval = 0.01;
  // [shear]
  Scalar end_time = 500, output_interval = 1.0, series_interval = 0.01,
         checkpoint_interval = 10;
  // [coarsegrain]
  Scalar cg_cell_size = 0;
  Scalar window_begin = 400, window_end = 500;
  // [profiles]
  Scalar position_a = 0, position_b = 0.08;

  Vec3 cell_length() const { return size * wall_diameter; }
  // Checks every value; throws UsageError naming the key.
  void validate() const;
  std::string to_toml() const;
};

// Parses TOML text (missing keys keep their defaults; unknown keys are
// errors). `origin` names the source in error messages.
SceneConfig parse_config(const std::string& toml_text, const std::string& origin);
SceneConfig load_config(const std::string& path);
// Sets one value by its dotted key ("material.friction") from TOML value
// text ("0.4", "[25, 25, 20]"), then validates.
void set_value(SceneConfig& c, const std::string& dotted_key, const std::string& value);
// The built-in default scene (pipelines/lsc.toml's values).
inline SceneConfig default_config() { return SceneConfig{}; }

}  // namespace lsc
