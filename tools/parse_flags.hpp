// Flag parsing shared by every program: --help and --version exit 0, a bad
// flag exits with kExitUsage after CLI11's message.
#pragma once
#include <CLI/CLI.hpp>

#include "libcommon/cli.hpp"

namespace lsc {

// Parses flags; returns an exit code to stop with (help, version, bad flag), or -1.
inline int parse_flags(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  return -1;
}

}  // namespace lsc
