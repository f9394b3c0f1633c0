// Flag parsing shared by every program: --help and --version exit 0, a bad
// flag exits with kExitUsage after CLI11's message.
#pragma once
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "libcommon/base/cli.hpp"

namespace lsc {

// --help shows each option's default: the value its variable holds now.
inline void show_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) o->capture_default_str();
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) show_defaults(*sub);
}

// Edit distance between two flag names (Levenshtein).
inline std::size_t flag_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The first argument that names no flag of `app` (or its subcommands), and
// the flag nearest to it where it is a near miss ("" otherwise).
inline std::pair<std::string, std::string> unknown_flag(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  std::vector<const CLI::App*> apps{&app};  // the program and its subcommands
  for (std::size_t i = 0; i < apps.size(); ++i) {
    for (const CLI::Option* o : apps[i]->get_options()) {
      for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
      for (const std::string& n : o->get_snames()) names.push_back("-" + n);
    }
    for (const CLI::App* sub : apps[i]->get_subcommands([](const CLI::App*) { return true; }))
      apps.push_back(sub);
  }
  for (int k = 1; k < argc; ++k) {
    std::string a = argv[k];
    if (a.size() < 2 || a[0] != '-' || (a[1] >= '0' && a[1] <= '9') || a[1] == '.') continue;  // a value
    a = a.substr(0, a.find('='));
    if (std::find(names.begin(), names.end(), a) != names.end()) continue;
    std::string best;
    for (const std::string& n : names)
      if (best.empty() || flag_distance(a, n) < flag_distance(a, best)) best = n;
    // Only a near miss is suggested (a typo), not whatever flag is least far.
    if (!best.empty() && flag_distance(a, best) > std::max<std::size_t>(2, a.size() / 3)) best.clear();
    return {a, best};
  }
  return {};
}

// Parses flags; returns an exit code to stop with (help, version, bad flag),
// or -1. An unknown flag gets one line with the program and the nearest flag.
inline int parse_flags(CLI::App& app, int argc, char** argv) {
  show_defaults(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unknown flag first: it is the likely cause of whatever else failed
    // (a required flag misspelt is "missing" to CLI11).
    const auto [given, nearest] =
        e.get_exit_code() != 0 ? unknown_flag(app, argc, argv) : std::pair<std::string, std::string>{};
    if (!given.empty()) {
      const std::string prog = std::filesystem::path(argv[0]).filename().string();
      std::fprintf(stderr, "%s: error: %s is not a flag of %s%s (--help lists them)\n", prog.c_str(),
                   given.c_str(), prog.c_str(),
                   nearest.empty() ? "" : ("; did you mean " + nearest + "?").c_str());
      return kExitUsage;
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  return -1;
}

}  // namespace lsc
