// Progress of a long run on stderr: simulated time, steps/s, wall time, ETA.
// On a terminal one line is redrawn; otherwise (a batch job's log) a line
// is printed at most every 10 s, or, `sparse`, at each tenth of the run and
// at least every 5 minutes (a thermo log prints the other lines).
#pragma once
#include <chrono>
#include <string>

#include "libcommon/base/types.hpp"

namespace lsc {

// The last three parts of a path (case/seed/file in a study's runs
// folder): the prefix of the lines of parallel runs.
std::string short_name(const std::string& path);

class Progress {
 public:
  Progress(std::string label, Scalar t_end, bool sparse = false);
  // Reports simulated time t after `steps` steps in total since the start.
  void update(Scalar t, int64_t steps, bool force = false);
  void finish(Scalar t, int64_t steps);
  double elapsed() const;

 private:
  std::string label_;
  Scalar t_end_, t_start_ = -1;
  double interval_;
  bool tty_, sparse_;
  Scalar t_last_ = -1;  // simulated time of the last line
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace lsc
