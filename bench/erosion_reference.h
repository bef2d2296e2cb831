// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact references bench_erosion scores against (split out of bench_erosion.cpp): the stroke
// sampled at 1 kHz, the distance to the swept polyline, the exact swept volume inside a box by
// octree, and the surface error of a mesh against the swept capsules' boundary. mm throughout.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "oracle_geometry.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::bench {

using tetdrill::core::Vec3;
using namespace tetdrill::oracle;  // NOLINT: vector helpers and distances

constexpr int kSampleHz = 1000;     // haptic loop rate
constexpr double kDuration = 10.0;  // s
constexpr double kSpeed = 5.0;      // mm/s

/// Positions of the burr centre at 1 kHz moving at constant speed along a curve (arc-length
/// parametrised numerically).
template <typename Curve>
inline std::vector<Vec3> sampleStroke(Curve&& curve) {
  const int n = 200000;
  std::vector<double> s(n + 1, 0.0);
  std::vector<Vec3> p(n + 1);
  p[0] = curve(0.0);
  for (int i = 1; i <= n; ++i) {
    p[i] = curve(static_cast<double>(i) / n);
    s[i] = s[i - 1] + norm(sub(p[i], p[i - 1]));
  }
  if (s[n] < kSpeed * kDuration) {
    std::fprintf(stderr, "bench_erosion: stroke curve too short (%.2f mm)\n", s[n]);
    std::exit(1);
  }
  std::vector<Vec3> out;
  const int samples = static_cast<int>(kDuration * kSampleHz);
  std::size_t j = 0;
  for (int k = 0; k <= samples; ++k) {
    const double target = kSpeed * k / kSampleHz;
    while (j + 1 < s.size() && s[j + 1] < target) ++j;
    const double f = s[j + 1] > s[j] ? (target - s[j]) / (s[j + 1] - s[j]) : 0.0;
    out.push_back(lerp(p[j], p[j + 1], std::clamp(f, 0.0, 1.0)));
  }
  return out;
}

/// Distance from a point to a polyline, with a uniform grid of segment ids.
class PolylineDistance {
 public:
  PolylineDistance(std::vector<Vec3> pts, double reach, double cell)
      : pts_(std::move(pts)), reach_(reach), cell_(cell) {
    lo_ = hi_ = pts_.front();
    for (const auto& p : pts_)
      for (int d = 0; d < 3; ++d) {
        lo_[d] = std::min(lo_[d], p[d] - reach_);
        hi_[d] = std::max(hi_[d], p[d] + reach_);
      }
    for (int d = 0; d < 3; ++d) dims_[d] = static_cast<int>((hi_[d] - lo_[d]) / cell_) + 1;
    cells_.resize(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]);
    for (std::size_t i = 0; i + 1 < pts_.size(); ++i) {
      std::array<int, 3> a{}, b{};
      for (int d = 0; d < 3; ++d) {
        a[d] = cellOf(std::min(pts_[i][d], pts_[i + 1][d]) - reach_, d);
        b[d] = cellOf(std::max(pts_[i][d], pts_[i + 1][d]) + reach_, d);
      }
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x) cells_[index(x, y, z)].push_back(i);
    }
  }
  /// Exact distance (brute force when farther than `reach` from the polyline).
  [[nodiscard]] double operator()(const Vec3& p) const {
    const double d = atMostReach(p);
    return d < reach_ ? d : farDistance(p);
  }
  /// min(distance, reach): cheap, and a valid lower bound for "this cell is outside" tests.
  [[nodiscard]] double atMostReach(const Vec3& p) const {
    std::array<int, 3> c{};
    for (int d = 0; d < 3; ++d) {
      const double f = (p[d] - lo_[d]) / cell_;
      if (f < 0 || f >= dims_[d]) return reach_;
      c[d] = static_cast<int>(f);
    }
    double best = reach_;
    for (std::size_t i : cells_[index(c[0], c[1], c[2])]) {
      best = std::min(best, pointSegmentDistance(p, pts_[i], pts_[i + 1]));
    }
    return best;
  }

 private:
  double farDistance(const Vec3& p) const {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < pts_.size(); ++i)
      best = std::min(best, pointSegmentDistance(p, pts_[i], pts_[i + 1]));
    return best;
  }
  int cellOf(double x, int d) const {
    return std::clamp(static_cast<int>((x - lo_[d]) / cell_), 0, dims_[d] - 1);
  }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
  }
  std::vector<Vec3> pts_;
  double reach_;
  Vec3 lo_{}, hi_{};
  double cell_ = 1.0;
  std::array<int, 3> dims_{};
  std::vector<std::vector<std::size_t>> cells_;
};

/// The whole box as the material (sweptVolumeIn's default region).
struct WholeBox {
  [[nodiscard]] bool inside(const Vec3&) const { return true; }
  [[nodiscard]] double surfaceDistanceAtMostReach(const Vec3&) const { return HUGE_VAL; }
};

/// Volume of (union of balls of radius r along the polyline) inside the box [lo, hi] and inside
/// `region` (inside(p), and a lower bound of the distance to its boundary), by an adaptive octree
/// from the cube (qlo, size) down to `hMin`: cells provably outside the swept set are dropped,
/// cells provably inside it and away from the region's boundary are taken whole (if the region
/// holds their centre), and a finest cell counts by its centre.
template <typename Region = WholeBox>
double sweptVolumeIn(const PolylineDistance& dist, double r, const Vec3& lo, const Vec3& hi,
                     const Vec3& qlo, double size, double hMin, const Region& region = {}) {
  std::vector<std::pair<Vec3, double>> stack{{qlo, size}};
  double vol = 0.0;
  while (!stack.empty()) {
    const auto [c0, s] = stack.back();
    stack.pop_back();
    double boxPart = 1.0;
    for (int d = 0; d < 3; ++d) {
      boxPart *= std::max(0.0, std::min(c0[d] + s, hi[d]) - std::max(c0[d], lo[d]));
    }
    if (boxPart <= 0) continue;
    const Vec3 cen = add(c0, {s / 2, s / 2, s / 2});
    const double dc = dist.atMostReach(cen);
    const double half = s * std::sqrt(3.0) / 2;
    if (dc - r > half) continue;  // outside the swept set
    const bool sweptWhole = r - dc > half;
    if (s <= hMin) {
      if (dc <= r && region.inside(cen)) vol += boxPart;
      continue;
    }
    if (sweptWhole && region.surfaceDistanceAtMostReach(cen) > half) {
      if (region.inside(cen)) vol += boxPart;
      continue;
    }
    const double h = s / 2;
    for (int k = 0; k < 8; ++k) {
      stack.push_back({add(c0, {(k & 1) * h, ((k >> 1) & 1) * h, ((k >> 2) & 1) * h}), h});
    }
  }
  return vol;
}

struct SurfaceError {
  double rms = 0.0, max = 0.0;
  std::size_t vertices = 0;
};

inline SurfaceError surfaceError(const std::vector<Vec3>& verts, const PolylineDistance& dist,
                                 double r) {
  SurfaceError e;
  double sum = 0.0;
  for (const auto& p : verts) {
    const double d = std::abs(dist(p) - r);
    sum += d * d;
    e.max = std::max(e.max, d);
  }
  e.vertices = verts.size();
  e.rms = verts.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(verts.size()));
  return e;
}

inline bool onBoxBoundary(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& lo,
                          const Vec3& hi) {
  const double tol = 1e-9 * (1.0 + std::abs(hi[0] - lo[0]));
  for (int d = 0; d < 3; ++d) {
    for (double w : {lo[d], hi[d]}) {
      if (std::abs(a[d] - w) < tol && std::abs(b[d] - w) < tol && std::abs(c[d] - w) < tol) {
        return true;
      }
    }
  }
  return false;
}

/// Unique points (exact bit equality) of a list of positions.
inline std::vector<Vec3> uniquePoints(std::vector<Vec3> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace tetdrill::bench
