// SPDX-License-Identifier: AGPL-3.0-or-later
// CarveField (carve.h): point values for the two leaf rules and conservative box bounds from a
// min/max pyramid.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "tetdrill/core/carve.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

namespace {
constexpr double kOutside = -1.0;  // the value of "no material" outside the grid

// The finest pyramid level at which the sample range [a0, a1] spans at most 2 blocks per axis
// (so at most 8 blocks are read), or the coarsest level there is.
std::size_t spanLevel(const std::array<std::size_t, 3>& a0, const std::array<std::size_t, 3>& a1,
                      std::size_t levels) {
  std::size_t level = 0;
  for (;; ++level) {
    bool ok = true;
    for (int a = 0; a < 3; ++a) ok = ok && (a1[a] >> level) - (a0[a] >> level) <= 1;
    if (ok || level + 1 == levels) return level;
  }
}
}  // namespace

CarveField::CarveField(FieldGrid grid, std::vector<float> values)
    : field_(grid, std::move(values)) {
  for (const float v : field_.values()) {
    if (!std::isfinite(v)) throw InputError("carve field: a value is not finite");
  }
  // Level 0 is the samples themselves (not copied: min = max = value).
  Level base;
  base.size = grid.size;
  levels_.push_back(std::move(base));
  const std::vector<float>& samples = field_.values();
  while (levels_.back().size[0] > 1 || levels_.back().size[1] > 1 || levels_.back().size[2] > 1) {
    const Level& f = levels_.back();
    const float* fmin = levels_.size() == 1 ? samples.data() : f.min.data();
    const float* fmax = levels_.size() == 1 ? samples.data() : f.max.data();
    Level c;
    for (int a = 0; a < 3; ++a) c.size[a] = (f.size[a] + 1) / 2;
    const std::size_t n = c.size[0] * c.size[1] * c.size[2];
    c.min.assign(n, 0.0f);
    c.max.assign(n, 0.0f);
    for (std::size_t k = 0; k < c.size[2]; ++k)
      for (std::size_t j = 0; j < c.size[1]; ++j)
        for (std::size_t i = 0; i < c.size[0]; ++i) {
          float lo = HUGE_VALF, hi = -HUGE_VALF;
          for (std::size_t dk = 0; dk < 2; ++dk)
            for (std::size_t dj = 0; dj < 2; ++dj)
              for (std::size_t di = 0; di < 2; ++di) {
                const std::size_t x = std::min(2 * i + di, f.size[0] - 1);
                const std::size_t y = std::min(2 * j + dj, f.size[1] - 1);
                const std::size_t z = std::min(2 * k + dk, f.size[2] - 1);
                const std::size_t s = x + f.size[0] * (y + f.size[1] * z);
                lo = std::min(lo, fmin[s]);
                hi = std::max(hi, fmax[s]);
              }
          const std::size_t t = i + c.size[0] * (j + c.size[1] * k);
          c.min[t] = lo;
          c.max[t] = hi;
        }
    levels_.push_back(std::move(c));
  }
  // Thin voxels: runs of material of at most 2 samples along an axis.
  const std::array<std::size_t, 3> n = grid.size;
  std::vector<std::uint8_t> thin(samples.size(), 0);
  for (int a = 0; a < 3; ++a) {
    const std::size_t stride = a == 0 ? 1 : a == 1 ? n[0] : n[0] * n[1];
    const std::size_t lines = samples.size() / n[a];
    for (std::size_t l = 0; l < lines; ++l) {
      const std::size_t start = a == 0   ? l * n[0]
                                : a == 1 ? (l % n[0]) + (l / n[0]) * n[0] * n[1]
                                         : l;
      for (std::size_t i = 0; i < n[a];) {
        if (!(samples[start + i * stride] >= 0.0f)) {
          ++i;
          continue;
        }
        std::size_t e = i;
        while (e < n[a] && samples[start + e * stride] >= 0.0f) ++e;
        if (e - i <= 2) {
          for (std::size_t m = i; m < e; ++m) thin[start + m * stride] = 1;
        }
        i = e;
      }
    }
  }
  thin_.push_back(std::move(thin));
  for (std::size_t L = 1; L < levels_.size(); ++L) {
    const std::array<std::size_t, 3>& fs = levels_[L - 1].size;
    const std::array<std::size_t, 3>& cs = levels_[L].size;
    const std::vector<std::uint8_t>& f = thin_.back();
    std::vector<std::uint8_t> c(cs[0] * cs[1] * cs[2], 0);
    for (std::size_t k = 0; k < fs[2]; ++k)
      for (std::size_t j = 0; j < fs[1]; ++j)
        for (std::size_t i = 0; i < fs[0]; ++i) {
          if (f[i + fs[0] * (j + fs[1] * k)]) c[i / 2 + cs[0] * (j / 2 + cs[1] * (k / 2))] = 1;
        }
    thin_.push_back(std::move(c));
  }
}

bool CarveField::touchesThin(const Vec3& lo, const Vec3& hi) const {
  const FieldGrid& g = grid();
  std::array<std::size_t, 3> a0{}, a1{};
  for (int a = 0; a < 3; ++a) {
    const double n1 = static_cast<double>(g.size[a] - 1);
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || hi[a] < -0.5 || lo[a] > n1 + 0.5) {
      return false;
    }
    a0[a] = static_cast<std::size_t>(std::clamp(std::floor(lo[a]), 0.0, n1));
    a1[a] = static_cast<std::size_t>(std::clamp(std::ceil(hi[a]), 0.0, n1));
  }
  const std::size_t level = spanLevel(a0, a1, levels_.size());
  const std::array<std::size_t, 3>& sz = levels_[level].size;
  const std::vector<std::uint8_t>& t = thin_[level];
  for (std::size_t k = a0[2] >> level; k <= a1[2] >> level; ++k)
    for (std::size_t j = a0[1] >> level; j <= a1[1] >> level; ++j)
      for (std::size_t i = a0[0] >> level; i <= a1[0] >> level; ++i) {
        if (t[i + sz[0] * (j + sz[1] * k)]) return true;
      }
  return false;
}

double CarveField::value(const Vec3& p, CarveRule rule) const {
  const Vec3 q = toIndex(p);
  const FieldGrid& g = grid();
  if (rule == CarveRule::kNearestVoxel) {
    std::array<std::size_t, 3> i{};
    for (int a = 0; a < 3; ++a) {
      const double r = std::floor(q[a] + 0.5);
      if (!(r >= 0.0) || r > static_cast<double>(g.size[a] - 1)) return kOutside;
      i[a] = static_cast<std::size_t>(r);
    }
    return values()[i[0] + g.size[0] * (i[1] + g.size[1] * i[2])];
  }
  for (int a = 0; a < 3; ++a) {
    if (!(q[a] >= 0.0) || q[a] > static_cast<double>(g.size[a] - 1)) return kOutside;
  }
  return field_.distance(p);  // trilinear inside the grid (no extrapolation there)
}

void CarveField::bounds(const Vec3& lo, const Vec3& hi, CarveRule rule, double& min,
                        double& max) const {
  const FieldGrid& g = grid();
  // Material region of the rule in index space: [0, n-1] (trilinear) or [-0.5, n-0.5] (voxels).
  const double margin = rule == CarveRule::kNearestVoxel ? 0.5 : 0.0;
  bool outside = false;
  std::array<std::size_t, 3> a0{}, a1{};
  for (int a = 0; a < 3; ++a) {
    const double n1 = static_cast<double>(g.size[a] - 1);
    if (!(lo[a] >= -margin) || !(hi[a] <= n1 + margin)) outside = true;
    if (hi[a] < -margin || lo[a] > n1 + margin || !std::isfinite(lo[a]) || !std::isfinite(hi[a])) {
      min = max = kOutside;  // the box misses the grid
      return;
    }
    // The samples of the cells the box touches (and the nearest samples of its points).
    a0[a] = static_cast<std::size_t>(std::clamp(std::floor(lo[a]), 0.0, n1));
    a1[a] = static_cast<std::size_t>(std::clamp(std::ceil(hi[a]), 0.0, n1));
  }
  const std::size_t level = spanLevel(a0, a1, levels_.size());
  const Level& L = levels_[level];
  const float* lmin = level == 0 ? values().data() : L.min.data();
  const float* lmax = level == 0 ? values().data() : L.max.data();
  double mn = outside ? kOutside : HUGE_VAL, mx = outside ? kOutside : -HUGE_VAL;
  for (std::size_t k = a0[2] >> level; k <= a1[2] >> level; ++k)
    for (std::size_t j = a0[1] >> level; j <= a1[1] >> level; ++j)
      for (std::size_t i = a0[0] >> level; i <= a1[0] >> level; ++i) {
        const std::size_t s = i + L.size[0] * (j + L.size[1] * k);
        mn = std::min(mn, double(lmin[s]));
        mx = std::max(mx, double(lmax[s]));
      }
  min = mn;
  max = mx;
}

int carveDepthFor(const std::array<Vec3, 4>& p, const CarveParams& params) {
  if (!(params.leafEdgeMm > 0.0)) return params.maxDepth;
  double longest = 0.0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) longest = std::max(longest, norm(sub(p[a], p[b])));
  int d = 0;
  while (d < params.maxDepth && longest > params.leafEdgeMm) {
    longest *= 0.5;
    ++d;
  }
  return d;
}

}  // namespace tetdrill::core
