// The common start of the engine benchmarks: a settled bed from lsc-fill
// (filled.h5) with its scene, the walls set moving at +-V0/2 as in a shear.
#pragma once
#include <string>

#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/shear_cell.hpp"

namespace lsc {

struct FilledBed {
  State state;
  SceneConfig config;
};

inline FilledBed read_sheared_bed(const std::string& path) {
  const h5::File f = open_checked(path, "state");
  FilledBed b{read_state(f.open_group("state")), parse_stored_config(read_provenance(f).config_toml, path)};
  set_wall_velocities(b.state, b.config.shear_speed);
  return b;
}

}  // namespace lsc
