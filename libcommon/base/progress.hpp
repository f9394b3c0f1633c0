// Progress of a long run on stderr: simulated time, steps/s, wall time, ETA.
// On a terminal one line is redrawn; otherwise a line is printed at most
// every 10 s, unless `tty_only` (a thermo log prints the lines instead).
#pragma once
#include <chrono>
#include <string>

#include "libcommon/base/types.hpp"

namespace lsc {

class Progress {
 public:
  Progress(std::string label, Scalar t_end, bool tty_only = false);
  // Reports simulated time t after `steps` steps in total since the start.
  void update(Scalar t, int64_t steps, bool force = false);
  void finish(Scalar t, int64_t steps);
  double elapsed() const;

 private:
  std::string label_;
  Scalar t_end_, t_start_ = -1;
  double interval_;
  bool tty_, silent_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace lsc
