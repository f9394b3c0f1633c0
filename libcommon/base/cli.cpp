#include "libcommon/base/cli.hpp"

#include <cstdio>
#include <exception>

#include "libcommon/base/output_claim.hpp"

namespace lsc {

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) {
    if (k) s += ' ';
    s += argv[k];
  }
  return s;
}

int guarded_main(const char* program, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    // A stop that was asked for (a signal) is not an error: "stopped".
    const int sig = stop_requested();
    std::fprintf(stderr, "%s: %s: %s\n", program, sig ? "stopped" : "error", e.what());
    return sig ? 128 + sig : kExitFailure;  // stopped by a signal, cleanly
  }
}

}  // namespace lsc
