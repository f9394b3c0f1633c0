// Flag parsing shared by every program: --help and --version exit 0, a bad
// flag exits with kExitUsage after CLI11's message.
#pragma once
#include <CLI/CLI.hpp>

#include "libcommon/base/cli.hpp"

namespace lsc {

// --help shows each option's default: the value its variable holds now.
inline void show_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) o->capture_default_str();
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) show_defaults(*sub);
}

// Parses flags; returns an exit code to stop with (help, version, bad flag), or -1.
inline int parse_flags(CLI::App& app, int argc, char** argv) {
  show_defaults(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  return -1;
}

}  // namespace lsc
