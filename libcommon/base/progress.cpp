#include "libcommon/base/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace lsc {

namespace {
std::string hms(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--:--";
  const long v = static_cast<long>(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", v / 3600, (v / 60) % 60, v % 60);
  return buf;
}
}  // namespace

std::string short_name(const std::string& path) {
  std::size_t cut = path.size();
  for (int parts = 0; parts < 3 && cut != std::string::npos && cut > 0; ++parts)
    cut = path.rfind('/', cut - 1);
  return cut == std::string::npos || path.empty() ? path : path.substr(cut + 1);
}

Progress::Progress(std::string label, Scalar t_end, bool sparse)
    : label_(std::move(label)),
      t_end_(t_end),
      interval_(10.0),
      tty_(isatty(STDERR_FILENO)),
      sparse_(sparse && !tty_) {
  start_ = last_ = std::chrono::steady_clock::now();
  if (tty_) interval_ = 0.5;
  if (sparse_) interval_ = 300;
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(Scalar t, int64_t steps, bool force) {
  if (t_start_ < 0) t_start_ = t_last_ = t;
  const auto now = std::chrono::steady_clock::now();
  const bool tenth = sparse_ && t - t_last_ >= 0.1 * (t_end_ - t_start_);
  if (!force && !tenth && std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  t_last_ = t;
  const double wall = elapsed();
  const double rate = wall > 0 ? steps / wall : 0;
  const double eta = t > t_start_ ? wall * (t_end_ - t) / (t - t_start_) : -1;
  std::fprintf(stderr, "%s%s: t = %.4g / %.4g s, %.3g steps/s, wall %s, ETA %s%s", tty_ ? "\r" : "",
               label_.c_str(), t, t_end_, rate, hms(wall).c_str(), hms(eta).c_str(), tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void Progress::finish(Scalar t, int64_t steps) {
  update(t, steps, true);
  if (tty_) std::fputc('\n', stderr);
}

}  // namespace lsc
