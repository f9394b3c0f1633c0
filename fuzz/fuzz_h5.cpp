// libFuzzer target: the HDF5 readers, as the stages use them. The input is
// written to a file and read as each kind of file the pipeline passes on
// (particles, state, snapshots, fields): kind and schema checks, the
// provenance and its scene, read_state, every snapshot, contact list and
// series row, and the field arrays. Any input must be read or refused with
// an lsc::Error, never crash (built with ASan and UBSan).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "libcommon/analysis/profiles.hpp"
#include "libcommon/io/h5.hpp"
#include "libcommon/io/schema.hpp"
#include "libcommon/scene/config.hpp"

namespace {

using namespace lsc;

void read_as_its_kind(const std::string& path) {
  const h5::File f = h5::File::open(path);
  const Provenance p = read_provenance(f);
  (void)parse_config(p.config_toml, path + ": /config");
  const std::string kind = f.attr_string("kind");
  if (kind == "particles") {
    check_kind(f, kind);
    (void)f.open_group("particles").read_f64("diameter");
  } else if (kind == "state") {
    check_kind(f, kind);
    (void)read_state(f.open_group("state"));
  } else if (kind == "snapshots") {
    check_kind(f, kind);
    const SnapshotReader r(f);
    (void)r.initial();
    (void)r.series();
    for (std::size_t k = 0; k < r.size(); ++k) (void)r.read(k);
  } else if (kind == "fields") {
    check_kind(f, kind);
    for (const char* name : {"grid/y_edges", "grid/z_edges", "grid/y_centres", "grid/z_centres"})
      (void)f.read_f64(name);
    const std::size_t n = f.read_f64("snapshots/time").size();
    for (std::size_t k = 0; k < n; ++k)
      for (const char* name : {"snapshots/phi", "snapshots/pressure", "snapshots/stress"})
        (void)f.read_row_f64(name, k);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const std::string path = "/dev/shm/lsc-fuzz-" + std::to_string(::getpid()) + ".h5";
  FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) return 0;
  std::fwrite(data, 1, size, out);
  std::fclose(out);
  try {
    read_as_its_kind(path);
  } catch (const Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
