// Shared command-line conventions: one-line errors, exit codes, checks of
// numeric parameters, and the provenance string stored in output files.
#pragma once
#include <fmt/core.h>

#include <cmath>
#include <string>

#include "libcommon/base/types.hpp"

namespace lsc {

// Exit codes of every program.
inline constexpr int kExitUsage = 2;    // bad flags or values
inline constexpr int kExitFailure = 1;  // bad input file or failed run

// A bad flag or parameter value (exit code kExitUsage).
struct UsageError : Error {
  using Error::Error;
};

// Throws lsc::UsageError("<name> <what> (got <value>)") unless ok.
inline void require(bool ok, const std::string& name, const std::string& what, double value) {
  if (!ok) throw UsageError(fmt::format("{} {} (got {:.6g})", name, what, value));
}
inline void require_positive(const std::string& name, double v) {
  require(std::isfinite(v) && v > 0, name, "must be a positive finite number", v);
}
inline void require_nonnegative(const std::string& name, double v) {
  require(std::isfinite(v) && v >= 0, name, "must be a finite number >= 0", v);
}
inline void require_poisson(const std::string& name, double v) {
  require(std::isfinite(v) && v > -1 && v < 0.5, name, "must lie in (-1, 0.5)", v);
}

// The command line as one string, for the files a program writes.
std::string command_line(int argc, char** argv);

// Runs `body` and turns every failure into a one-line message on stderr and
// a non-zero exit code (kExitUsage for a UsageError).
int guarded_main(const char* program, int (*body)(int, char**), int argc, char** argv);

}  // namespace lsc
