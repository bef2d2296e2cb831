// SPDX-License-Identifier: AGPL-3.0-or-later
// ImageGrid index <-> physical (LPS mm) maps and CtVolume sampling.
#include <algorithm>
#include <cmath>

#include "small_linalg.h"
#include "tetdrill/io/ct_volume.h"

namespace tetdrill::io {

// ---- ImageGrid / CtVolume ---------------------------------------------------------------------

core::Vec3 ImageGrid::toPhysical(const core::Vec3& ijk) const {
  core::Vec3 p = origin;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p[r] += direction[3 * r + c] * spacing[c] * ijk[c];
  }
  return p;
}

core::Vec3 ImageGrid::toIndex(const core::Vec3& p) const {
  linalg::Mat3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = direction[3 * r + c] * spacing[c];
  }
  const linalg::Vec3d d(p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]);
  const linalg::Vec3d q = m.inverse() * d;
  return {q[0], q[1], q[2]};
}

bool ImageGrid::sameGeometry(const ImageGrid& o) const {
  if (size != o.size) return false;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(spacing[a] - o.spacing[a]) > 1e-6 || std::abs(origin[a] - o.origin[a]) > 1e-6) {
      return false;
    }
  }
  for (int a = 0; a < 9; ++a) {
    if (std::abs(direction[a] - o.direction[a]) > 1e-6) return false;
  }
  return true;
}

float CtVolume::sampleIndex(const core::Vec3& ijk) const {
  std::array<std::size_t, 3> i0{};
  std::array<double, 3> t{};
  for (int a = 0; a < 3; ++a) {
    const double maxIndex = static_cast<double>(size[a] - 1);
    const double x = std::clamp(ijk[a], 0.0, maxIndex);
    const double f = std::min(std::floor(x), std::max(maxIndex - 1.0, 0.0));
    i0[a] = static_cast<std::size_t>(f);
    t[a] = size[a] > 1 ? x - f : 0.0;
  }
  double value = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1.0;
    std::array<std::size_t, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const bool hi = ((corner >> a) & 1) != 0;
      if (hi && size[a] == 1) {
        w = 0.0;
        break;
      }
      c[a] = i0[a] + (hi ? 1 : 0);
      w *= hi ? t[a] : 1.0 - t[a];
    }
    if (w != 0.0) value += w * hu[index(c[0], c[1], c[2])];
  }
  return static_cast<float>(value);
}

std::array<float, 2> CtVolume::huRange() const {
  if (hu.empty()) return {0.f, 0.f};
  const auto [lo, hi] = std::minmax_element(hu.begin(), hu.end());
  return {*lo, *hi};
}

}  // namespace tetdrill::io
