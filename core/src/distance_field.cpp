// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/distance_field.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::core {

DistanceField::DistanceField(FieldGrid grid, std::vector<float> valuesMm)
    : grid_(grid), values_(std::move(valuesMm)) {
  const std::size_t n = grid_.size[0] * grid_.size[1] * grid_.size[2];
  if (n == 0) throw InputError("distance field: empty grid");
  if (values_.size() != n) {
    throw InputError("distance field: " + std::to_string(values_.size()) + " values for " +
                     std::to_string(n) + " samples");
  }
  for (double s : grid_.spacing) {
    if (!(s > 0.0) || !std::isfinite(s)) throw InputError("distance field: spacing must be > 0");
  }
  // M = direction * diag(spacing); indexFromPhysical_ = M^-1 (cofactors / determinant).
  std::array<double, 9> m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[3 * r + c] = grid_.direction[3 * r + c] * grid_.spacing[c];
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  if (!(std::abs(det) > 1e-12)) throw InputError("distance field: singular direction matrix");
  auto& inv = indexFromPhysical_;
  inv[0] = (m[4] * m[8] - m[5] * m[7]) / det;
  inv[1] = (m[2] * m[7] - m[1] * m[8]) / det;
  inv[2] = (m[1] * m[5] - m[2] * m[4]) / det;
  inv[3] = (m[5] * m[6] - m[3] * m[8]) / det;
  inv[4] = (m[0] * m[8] - m[2] * m[6]) / det;
  inv[5] = (m[2] * m[3] - m[0] * m[5]) / det;
  inv[6] = (m[3] * m[7] - m[4] * m[6]) / det;
  inv[7] = (m[1] * m[6] - m[0] * m[7]) / det;
  inv[8] = (m[0] * m[4] - m[1] * m[3]) / det;
}

Vec3 DistanceField::toIndex(const Vec3& p) const {
  const Vec3 d{p[0] - grid_.origin[0], p[1] - grid_.origin[1], p[2] - grid_.origin[2]};
  Vec3 q{};
  for (int r = 0; r < 3; ++r) {
    q[r] = indexFromPhysical_[3 * r] * d[0] + indexFromPhysical_[3 * r + 1] * d[1] +
           indexFromPhysical_[3 * r + 2] * d[2];
  }
  return q;
}

Vec3 DistanceField::toPhysical(const Vec3& ijk) const {
  Vec3 p = grid_.origin;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p[r] += grid_.direction[3 * r + c] * grid_.spacing[c] * ijk[c];
  return p;
}

DistanceSample DistanceField::sample(const Vec3& p) const {
  DistanceSample out;
  if (values_.empty()) return out;
  const Vec3 q = toIndex(p);
  Vec3 qc{};
  std::array<std::size_t, 3> i0{};
  std::array<double, 3> t{};
  std::array<bool, 3> clamped{};
  for (int a = 0; a < 3; ++a) {
    const double maxIndex = static_cast<double>(grid_.size[a] - 1);
    qc[a] = std::clamp(q[a], 0.0, maxIndex);
    clamped[a] = qc[a] != q[a];
    const double f = std::min(std::floor(qc[a]), std::max(maxIndex - 1.0, 0.0));
    i0[a] = static_cast<std::size_t>(f);
    t[a] = grid_.size[a] > 1 ? qc[a] - f : 0.0;
  }
  const std::size_t nx = grid_.size[0], nxy = grid_.size[0] * grid_.size[1];
  const std::array<std::size_t, 3> step{grid_.size[0] > 1 ? std::size_t{1} : 0,
                                        grid_.size[1] > 1 ? nx : 0, grid_.size[2] > 1 ? nxy : 0};
  const std::size_t base = i0[0] + nx * i0[1] + nxy * i0[2];
  double c[2][2][2];
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di)
        c[dk][dj][di] = values_[base + di * step[0] + dj * step[1] + dk * step[2]];
  const double tx = t[0], ty = t[1], tz = t[2];
  const auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
  const double c00 = lerp(c[0][0][0], c[0][0][1], tx), c01 = lerp(c[0][1][0], c[0][1][1], tx);
  const double c10 = lerp(c[1][0][0], c[1][0][1], tx), c11 = lerp(c[1][1][0], c[1][1][1], tx);
  const double c0 = lerp(c00, c01, ty), c1 = lerp(c10, c11, ty);
  double value = lerp(c0, c1, tz);
  // Gradient in index space, then to physical space (chain rule: A^T g, A = d index / d p).
  Vec3 g{};
  g[0] = lerp(lerp(c[0][0][1] - c[0][0][0], c[0][1][1] - c[0][1][0], ty),
              lerp(c[1][0][1] - c[1][0][0], c[1][1][1] - c[1][1][0], ty), tz);
  g[1] = lerp(lerp(c[0][1][0] - c[0][0][0], c[0][1][1] - c[0][0][1], tx),
              lerp(c[1][1][0] - c[1][0][0], c[1][1][1] - c[1][0][1], tx), tz);
  g[2] = lerp(c10 - c00, c11 - c01, ty);
  for (int a = 0; a < 3; ++a)
    if (grid_.size[a] < 2 || clamped[a]) g[a] = 0.0;
  for (int r = 0; r < 3; ++r) {
    out.gradient[r] = indexFromPhysical_[r] * g[0] + indexFromPhysical_[3 + r] * g[1] +
                      indexFromPhysical_[6 + r] * g[2];
  }
  if (clamped[0] || clamped[1] || clamped[2]) {
    const Vec3 pc = toPhysical(qc);
    const Vec3 d{p[0] - pc[0], p[1] - pc[1], p[2] - pc[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    value += len;
    if (len > 0) {
      for (int r = 0; r < 3; ++r) out.gradient[r] += d[r] / len;
    }
  }
  out.distanceMm = value;
  return out;
}

}  // namespace tetdrill::core
