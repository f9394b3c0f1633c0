// For tests that run the programs: a work folder per test process,
// /tmp/<test program>_<pid>/ (removed when the tests end), paths in it, and
// shell commands whose stderr is kept there, and a filled bed made once.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace lsc::test {

inline std::filesystem::path workdir() {
  static const std::filesystem::path d = [] {
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").filename().string();
    std::filesystem::path p = std::filesystem::temp_directory_path() / (exe + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}
inline std::string at(const std::string& name) { return (workdir() / name).string(); }

struct RemoveWorkdir : ::testing::Environment {
  void TearDown() override { std::filesystem::remove_all(workdir()); }
};
inline const ::testing::Environment* const kRemoveWorkdir =
    ::testing::AddGlobalTestEnvironment(new RemoveWorkdir);

// Runs `cmd` with its stderr in the work folder; the exit code (-1: killed).
inline int sh(const std::string& cmd) {
  const int rc = std::system((cmd + " 2>" + at("stderr.txt")).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
inline std::string last_stderr() {
  std::ifstream in(at("stderr.txt"));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The whole content of a file ("" if it cannot be read).
inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// particles.h5 and filled.h5 of a scene (lsc-generate's flags) at friction
// mu in the work folder, made once per test process by the programs in
// LSC_BIN_DIR (one scene per process: another one is a test error).
inline void make_filled_once(const std::string& scene, const std::string& mu) {
  static bool done = false;
  static std::string made;
  if (done) {
    ASSERT_EQ(scene + " --mu " + mu, made) << "make_filled_once: one scene per test process";
    return;
  }
  made = scene + " --mu " + mu;
  const std::string bin = LSC_BIN_DIR;
  ASSERT_EQ(sh(bin + "/lsc-generate" + scene + " -o " + at("particles.h5")), 0) << last_stderr();
  ASSERT_EQ(sh(bin + "/lsc-fill -q -i " + at("particles.h5") + " -o " + at("filled.h5") + " --mu " + mu), 0)
      << last_stderr();
  done = true;
}

}  // namespace lsc::test
