// What every program does before it works on an output file: refuse an
// output that is one of its inputs, that is not a regular file, or that lies
// in a folder that does not exist (or cannot be written), take a lock so that a second process writing the
// same output is refused at once, and remove the temporary files that a
// killed earlier run of the same output left behind. Also: SIGINT, SIGTERM
// and SIGHUP as a clean stop for the long stages.
#pragma once
#include <string>
#include <vector>

namespace lsc {

// Holds <output>.lock (flock) for its lifetime and removes it at the end.
class OutputClaim {
 public:
  OutputClaim(const std::string& output, const std::vector<std::string>& inputs);
  ~OutputClaim();
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;

 private:
  std::string lock_path_;
  int fd_ = -1;
};

// The file that writing the output `path` replaces: `path` itself, or,
// where `path` is a symbolic link, the file it points to (followed to the
// end, so that the link stays a link). Throws lsc::UsageError where that is
// not a regular file (a device such as /dev/null, a FIFO, a folder): an
// output is written to a temporary and renamed onto its path, which would
// replace the device node itself.
std::string output_target(const std::string& path);

// Removes <path>.tmp.<pid> files whose process no longer runs.
void remove_stale_temporaries(const std::string& path);

// After install_stop_signals(), SIGINT/SIGTERM/SIGHUP set a flag instead of
// killing the process; stop_requested() reports it (the signal number, or
// 0), and check_stop(where) throws lsc::Error "<where>: stopped by signal N"
// once it is set, so that temporary files are removed on the way out.
void install_stop_signals();
int stop_requested();
void check_stop(const std::string& where);

}  // namespace lsc
