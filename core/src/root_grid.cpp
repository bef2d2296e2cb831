// SPDX-License-Identifier: AGPL-3.0-or-later
// The uniform grid of roots (root_grid.h).
#include "root_grid.h"

#include <algorithm>
#include <cmath>

namespace tetdrill::core::hierarchy {

namespace {

std::array<Vec3, 2> rootBox(const TetMesh& mesh, std::uint32_t r) {
  std::array<Vec3, 2> b = {mesh.point(mesh.tets[r][0]), mesh.point(mesh.tets[r][0])};
  for (int k = 1; k < 4; ++k) {
    const Vec3 p = mesh.point(mesh.tets[r][k]);
    for (int j = 0; j < 3; ++j) {
      b[0][j] = std::min(b[0][j], p[j]);
      b[1][j] = std::max(b[1][j], p[j]);
    }
  }
  return b;
}

}  // namespace

void RootGrid::cellRange(const std::array<Vec3, 2>& box, std::array<int, 3>& c0,
                         std::array<int, 3>& c1) const {
  for (int j = 0; j < 3; ++j) {
    const double a = std::floor((box[0][j] - lo_[j]) / cell_);
    const double b = std::floor((box[1][j] - lo_[j]) / cell_);
    c0[j] = static_cast<int>(std::clamp(a, 0.0, static_cast<double>(dims_[j] - 1)));
    c1[j] = static_cast<int>(std::clamp(b, 0.0, static_cast<double>(dims_[j] - 1)));
  }
}

void RootGrid::build(const TetMesh& mesh) {
  const auto n = static_cast<std::uint32_t>(mesh.tets.size());
  std::array<Vec3, 2> all = rootBox(mesh, 0);
  double meanEdge = 0.0;
  for (std::uint32_t r = 0; r < n; ++r) {
    const auto b = rootBox(mesh, r);
    for (int j = 0; j < 3; ++j) {
      all[0][j] = std::min(all[0][j], b[0][j]);
      all[1][j] = std::max(all[1][j], b[1][j]);
      meanEdge += (b[1][j] - b[0][j]) / 3.0;
    }
  }
  meanEdge /= n;
  lo_ = all[0];
  double ext = 0.0;
  for (int j = 0; j < 3; ++j) ext = std::max(ext, all[1][j] - all[0][j]);
  cell_ = std::max(meanEdge, ext / 128.0);
  if (!(cell_ > 0)) cell_ = 1.0;
  for (int j = 0; j < 3; ++j) {
    dims_[j] = std::max(1, static_cast<int>(std::ceil((all[1][j] - all[0][j]) / cell_)) + 1);
  }
  const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  std::vector<std::uint32_t> count(cells + 1, 0);
  auto forCells = [&](std::uint32_t r, auto&& fn) {
    std::array<int, 3> c0, c1;
    cellRange(rootBox(mesh, r), c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z) {
      for (int y = c0[1]; y <= c1[1]; ++y) {
        for (int x = c0[0]; x <= c1[0]; ++x) {
          fn((static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x);
        }
      }
    }
  };
  for (std::uint32_t r = 0; r < n; ++r) forCells(r, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  start_ = count;
  roots_.resize(count[cells]);
  for (std::uint32_t r = 0; r < n; ++r) forCells(r, [&](std::size_t c) { roots_[count[c]++] = r; });
  stamp_.assign(n, 0);
}

void RootGrid::near(const Vec3& a, const Vec3& b, double radius, std::vector<std::uint32_t>& out) {
  out.clear();
  std::array<Vec3, 2> box;
  for (int j = 0; j < 3; ++j) {
    box[0][j] = std::min(a[j], b[j]) - radius;
    box[1][j] = std::max(a[j], b[j]) + radius;
  }
  if (++stampNow_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stampNow_ = 1;
  }
  std::array<int, 3> c0, c1;
  cellRange(box, c0, c1);
  for (int z = c0[2]; z <= c1[2]; ++z) {
    for (int y = c0[1]; y <= c1[1]; ++y) {
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
        for (std::uint32_t i = start_[c]; i < start_[c + 1]; ++i) {
          const std::uint32_t r = roots_[i];
          if (stamp_[r] != stampNow_) {
            stamp_[r] = stampNow_;
            out.push_back(r);
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace tetdrill::core::hierarchy
