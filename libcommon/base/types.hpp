// Scalar, vector and error types shared by every module.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace lsc {

using Scalar = double;
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
using Quat = Eigen::Quaternion<Scalar>;
using Mat3 = Eigen::Matrix<Scalar, 3, 3>;

// A user-facing error: its message is one line naming the file, dataset or
// parameter at fault. Programs print it and exit non-zero.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr Scalar kPi = 3.14159265358979323846;
// "No value" in results (an empty cell's velocity, a series never steady).
inline constexpr Scalar kNaN = std::numeric_limits<Scalar>::quiet_NaN();

// Calls f(std::bool_constant<b>...) for the run-time flags b: the one
// template instance of f for this set of flags (a kernel per set of
// effects, without a hand-written ladder that doubles with each flag).
template <class F, class... Known>
void with_flags(F&& f) {
  f(Known{}...);
}
template <class F, class... Known, class... Rest>
void with_flags(F&& f, bool b, Rest... rest) {
  if (b)
    with_flags<F, Known..., std::true_type>(std::forward<F>(f), rest...);
  else
    with_flags<F, Known..., std::false_type>(std::forward<F>(f), rest...);
}

}  // namespace lsc
