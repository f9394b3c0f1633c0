// Ball-box volumes by inclusion-exclusion over closed-form "corner" volumes
// (in the spirit of Strobl, Formella & Poeschel 2016, J. Comput. Phys.
// 311:158), and segment-box lengths by slab clipping.
//
// In coordinates centred on the ball and scaled by its radius, the box
// indicator is a product over the axes of 1[l <= x <= u]. Because the unit
// ball is symmetric under every reflection x_i -> -x_i, each factor may be
// replaced (for volume purposes) by a sum of terms c * 1[x >= t] with t >= 0:
//   0 <= l < u:  1[x >= l] - 1[x >= u]
//   l < u <= 0:  1[x >= -u] - 1[x >= -l]           (reflected)
//   l < 0 < u:   2 1[x >= 0] - 1[x >= u] - 1[x >= -l]
// Expanding the product gives at most 27 volumes of the unit ball inside a
// corner {x >= a, y >= b, z >= c} with a, b, c >= 0, which have a closed form
// (unit_corner). Such a corner is empty as soon as a^2 + b^2 + c^2 >= 1, so
// no case analysis of which planes cut the ball is needed.
#include "libcommon/base/overlap.hpp"

#include <algorithm>
#include <cmath>

namespace lsc {
namespace {

// sqrt(1 - p^2 - q^2) clamped at 0: the half-chord of the unit circle left by
// the planes x = p and y = q.
Scalar half_chord(Scalar p, Scalar q) { return std::sqrt(std::max(Scalar(0), 1 - p * p - q * q)); }

// Volume of the unit ball inside the corner {x >= a, y >= b, z >= c}, with
// a, b, c >= 0. Divergence theorem with the origin as apex:
//   V = (Omega - a A_x - b A_y - c A_z) / 3,
// with Omega the area of the spherical triangle cut out by the three circles
// (Gauss-Bonnet: exterior angle pi/2 + atan2(pq, s_pq) at each vertex,
// geodesic curvature p / sqrt(1 - p^2) along the circle x_i = p) and A_x,
// A_y, A_z the flat faces (disc sectors minus triangles). Special cases:
// c = 0 gives half the two-plane wedge, b = c = 0 a quarter of the cap
// pi (1 - a)^2 (2 + a) / 3, a = b = c = 0 the octant pi / 6.
Scalar unit_corner(Scalar a, Scalar b, Scalar c) {
  if (a * a + b * b + c * c >= 1) return 0;  // corner point outside the ball: empty
  const Scalar s_ab = half_chord(a, b);
  const Scalar s_ac = half_chord(a, c);
  const Scalar s_bc = half_chord(b, c);
  // Arc angles of the boundary circles x = a, y = b, z = c around their axes.
  const Scalar phi_a = std::max(Scalar(0), kPi / 2 - std::atan2(b, s_ab) - std::atan2(c, s_ac));
  const Scalar phi_b = std::max(Scalar(0), kPi / 2 - std::atan2(a, s_ab) - std::atan2(c, s_bc));
  const Scalar phi_c = std::max(Scalar(0), kPi / 2 - std::atan2(a, s_ac) - std::atan2(b, s_bc));
  // Vertex terms: face triangles p q s_pq minus the vertex angle excess atan2(pq, s_pq).
  const Scalar vertices = a * b * s_ab - std::atan2(a * b, s_ab) + a * c * s_ac - std::atan2(a * c, s_ac) +
                          b * c * s_bc - std::atan2(b * c, s_bc);
  // Edge terms: arc curvature plus face sectors, p (1 - p^2 / 3) phi_p.
  const Scalar edges =
      a * (1 - a * a / 3) * phi_a + b * (1 - b * b / 3) * phi_b + c * (1 - c * c / 3) * phi_c;
  // Corner volume: pi/6 - abc + vertices/3 - edges/2.
  return std::max(Scalar(0), kPi / 6 - a * b * c + vertices / 3 - edges / 2);
}

// One axis factor 1[l <= x <= u] (with -1 <= l <= u <= 1) written as
// sum_k coef[k] * 1[x >= t[k]] with 0 <= t[k] < 1, up to reflection.
struct AxisTerms {
  int n = 0;
  Scalar coef[3] = {0, 0, 0};
  Scalar t[3] = {0, 0, 0};

  void add(Scalar c, Scalar threshold) {
    if (threshold >= 1) return;  // half-space beyond the ball: no volume
    coef[n] = c;
    t[n] = threshold;
    ++n;
  }
};

AxisTerms axis_terms(Scalar l, Scalar u) {
  AxisTerms terms;
  if (l >= 0) {  // interval on the positive side: difference of two half-spaces
    terms.add(1, l);
    terms.add(-1, u);
  } else if (u <= 0) {  // interval on the negative side: reflect it
    terms.add(1, -u);
    terms.add(-1, -l);
  } else {  // interval around the centre: both halves minus their tails
    terms.add(2, 0);
    terms.add(-1, u);
    terms.add(-1, -l);
  }
  return terms;
}

}  // namespace

Scalar sphere_box_volume(const Vec3& centre, Scalar radius, const Vec3& lo, const Vec3& hi) {
  if (!(radius > 0)) return 0;
  const Scalar r2 = radius * radius;
  Scalar near2 = 0;  // squared distance from the centre to the box
  Scalar far2 = 0;   // squared distance from the centre to the farthest box corner
  bool ball_inside = true;
  for (int i = 0; i < 3; ++i) {
    if (!(lo[i] < hi[i])) return 0;  // empty or degenerate box
    const Scalar dl = lo[i] - centre[i];
    const Scalar du = hi[i] - centre[i];
    const Scalar gap = std::max({Scalar(0), dl, -du});
    const Scalar reach = std::max(-dl, du);
    near2 += gap * gap;
    far2 += reach * reach;
    ball_inside = ball_inside && dl <= -radius && du >= radius;
  }
  if (near2 >= r2) return 0;                          // box outside the ball (or touching it)
  if (ball_inside) return 4 * kPi / 3 * r2 * radius;  // ball volume (4/3) pi r^3
  if (far2 <= r2) return (hi - lo).prod();            // box inside the ball: box volume

  AxisTerms axes[3];
  for (int i = 0; i < 3; ++i) {
    const Scalar l = std::max(Scalar(-1), (lo[i] - centre[i]) / radius);
    const Scalar u = std::min(Scalar(1), (hi[i] - centre[i]) / radius);
    axes[i] = axis_terms(l, u);
  }
  // Inclusion-exclusion: sum of signed corner volumes.
  Scalar sum = 0;
  for (int i = 0; i < axes[0].n; ++i) {
    for (int j = 0; j < axes[1].n; ++j) {
      for (int k = 0; k < axes[2].n; ++k) {
        const Scalar coef = axes[0].coef[i] * axes[1].coef[j] * axes[2].coef[k];
        sum += coef * unit_corner(axes[0].t[i], axes[1].t[j], axes[2].t[k]);
      }
    }
  }
  return std::max(Scalar(0), sum) * r2 * radius;
}

Scalar segment_box_length(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = b - a;
  Scalar t0 = 0;  // clipped parameter range of a + t d
  Scalar t1 = 1;
  int axis0 = -1, axis1 = -1;  // the axes whose faces set t0 and t1, if any
  Scalar face0 = 0, face1 = 0;
  for (int i = 0; i < 3; ++i) {
    if (lo[i] > hi[i]) return 0;  // empty box
    if (d[i] == 0) {              // parallel to the slab: all in or all out
      if (a[i] < lo[i] || a[i] > hi[i]) return 0;
      continue;
    }
    // Slab entry and exit parameters (Liang-Barsky).
    const bool forward = d[i] > 0;
    const Scalar enter_face = forward ? lo[i] : hi[i];
    const Scalar leave_face = forward ? hi[i] : lo[i];
    const Scalar enter = (enter_face - a[i]) / d[i];
    const Scalar leave = (leave_face - a[i]) / d[i];
    if (enter > t0) {
      t0 = enter;
      axis0 = i;
      face0 = enter_face;
    }
    if (leave < t1) {
      t1 = leave;
      axis1 = i;
      face1 = leave_face;
    }
    if (t0 >= t1) return 0;
  }
  // Clipped end points, put exactly on the faces that clip them.
  Vec3 p0 = a;
  Vec3 p1 = b;
  if (axis0 >= 0) {
    p0 = a + t0 * d;
    p0[axis0] = face0;
  }
  if (axis1 >= 0) {
    p1 = a + t1 * d;
    p1[axis1] = face1;
  }
  return (p1 - p0).norm();  // clipped length
}

Scalar sphere_box_volume_periodic(const Vec3& centre, Scalar radius, const Vec3& lo, const Vec3& hi,
                                  const Vec3& period, const std::array<bool, 3>& periodic) {
  if (!(radius > 0)) return 0;
  long long kmin[3] = {0, 0, 0};
  long long kmax[3] = {0, 0, 0};
  Scalar images = 1;  // number of images tried
  for (int i = 0; i < 3; ++i) {
    if (!periodic[i]) continue;
    if (!(period[i] > 0) || !std::isfinite(period[i])) {
      throw Error("sphere_box_volume_periodic: period on periodic axis " + std::to_string(i) +
                  " must be positive and finite");
    }
    if (!std::isfinite(lo[i]) || !std::isfinite(hi[i])) {
      throw Error("sphere_box_volume_periodic: box must be finite on periodic axis " + std::to_string(i));
    }
    if (!(lo[i] < hi[i])) return 0;
    // Images centre + k L with centre + k L + r > lo and centre + k L - r < hi
    // (one extra image either side is harmless: it contributes 0).
    const Scalar first = std::floor((lo[i] - radius - centre[i]) / period[i]);
    const Scalar last = std::ceil((hi[i] + radius - centre[i]) / period[i]);
    images *= last - first + 1;
    if (!(images <= 1e6)) {
      throw Error("sphere_box_volume_periodic: box spans more than 10^6 periods");
    }
    kmin[i] = static_cast<long long>(first);
    kmax[i] = static_cast<long long>(last);
  }
  Scalar sum = 0;
  for (long long kx = kmin[0]; kx <= kmax[0]; ++kx) {
    for (long long ky = kmin[1]; ky <= kmax[1]; ++ky) {
      for (long long kz = kmin[2]; kz <= kmax[2]; ++kz) {
        const Vec3 image(centre[0] + (periodic[0] ? kx * period[0] : 0),
                         centre[1] + (periodic[1] ? ky * period[1] : 0),
                         centre[2] + (periodic[2] ? kz * period[2] : 0));
        sum += sphere_box_volume(image, radius, lo, hi);
      }
    }
  }
  return sum;
}

}  // namespace lsc
