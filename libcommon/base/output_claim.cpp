#include "libcommon/base/output_claim.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>

#include "libcommon/base/cli.hpp"

namespace fs = std::filesystem;

namespace lsc {

namespace {

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

std::atomic<int> g_stop{0};
// The first signal asks for a clean stop; a second one kills as usual.
extern "C" void on_stop_signal(int sig) {
  g_stop.store(sig);
  ::signal(sig, SIG_DFL);
}

const char* kind_of(const fs::file_status& st) {
  switch (st.type()) {
    case fs::file_type::directory:
      return "a folder";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::fifo:
      return "a FIFO";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

}  // namespace

std::string output_target(const std::string& path) {
  fs::path p(path);
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw UsageError(path + ": too many levels of symbolic links");
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) throw UsageError(path + ": cannot read the symbolic link (" + ec.message() + ")");
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw UsageError(path + (p == fs::path(path) ? "" : " (-> " + p.string() + ")") + ": the output is " +
                     kind_of(st) + ", not a regular file; give the path of a file to write");
  return p.string();
}

void remove_stale_temporaries(const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string prefix = p.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
}

OutputClaim::OutputClaim(const std::string& output_path, const std::vector<std::string>& inputs) {
  const std::string output = output_target(output_path);
  for (const std::string& in : inputs)
    if (!in.empty() && same_file(in, output))
      throw UsageError(output_path + ": the output is also an input (" + in + "); write it elsewhere");
  const fs::path dir =
      fs::path(output).parent_path().empty() ? fs::path(".") : fs::path(output).parent_path();
  if (!fs::is_directory(dir)) throw UsageError(output + ": the folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError(output + ": the folder " + dir.string() + " is not writable");
  lock_path_ = output + ".lock";
  // Lock, then check that the file locked is still the one at the path (its
  // holder removes it when done); otherwise try again on the new one.
  for (;;) {
    fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ < 0) throw Error(lock_path_ + ": cannot create the lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw Error(output + ": another process is writing it (lock " + lock_path_ +
                  " held); wait for it or stop it");
    }
    struct stat held {
    }, named{};
    if (::fstat(fd_, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev)
      break;
    ::close(fd_);
  }
  remove_stale_temporaries(output);
}

OutputClaim::~OutputClaim() {
  if (fd_ < 0) return;
  ::unlink(lock_path_.c_str());
  ::close(fd_);
}

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESTART;  // interrupted system calls resume
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &sa, nullptr);
}

int stop_requested() { return g_stop.load(); }

void check_stop(const std::string& where) {
  if (const int sig = g_stop.load())
    throw Error(where + ": stopped by signal " + std::to_string(sig) + " (" + ::strsignal(sig) + ")");
}

}  // namespace lsc
