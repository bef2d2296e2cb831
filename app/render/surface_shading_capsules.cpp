// SPDX-License-Identifier: AGPL-3.0-or-later
// SurfaceShading's eroded capsules: the list (in the order they cut) and the grid of cells of
// twice the largest radius that finds the capsules near a point (capsuleNormal's query, in
// surface_shading.cpp, and the smooth cut's).
#include "tetdrill/render/surface_shading.h"

#include <algorithm>
#include <cmath>

namespace tetdrill::render {

void SurfaceShading::addCapsule(const core::Capsule& capsule) {
  eroded_.push_back(capsule);
  if (smooth_) smooth_->addCapsule(capsule);
  if (eroded_.size() == 1 || 2.0 * capsule.radius > gridCell_) {
    rebuildGrid();
  } else {
    insertIntoGrid(static_cast<std::uint32_t>(eroded_.size() - 1));
  }
}

void SurfaceShading::truncateCapsules(std::size_t count) {
  if (count >= eroded_.size()) return;
  eroded_.resize(count);
  clearRim();  // the scene is extracted again (fills it from the cut faces left)
  if (smooth_) smooth_->truncateCapsules(count);
  rebuildGrid();
}

void SurfaceShading::rebuildGrid() {
  erodedGrid_.clear();
  erodedBounds_.clear();
  double rMax = 0.0;
  for (const auto& c : eroded_) rMax = std::max(rMax, c.radius);
  gridCell_ = std::max(2.0 * rMax, 1e-3);
  for (std::uint32_t i = 0; i < eroded_.size(); ++i) insertIntoGrid(i);
}

void SurfaceShading::insertIntoGrid(std::uint32_t id) {
  const core::Capsule& c = eroded_[id];
  if (erodedBounds_.size() <= id) erodedBounds_.resize(std::size_t{id} + 1);
  erodedBounds_[id] = {0.5 * (c.a[0] + c.b[0]), 0.5 * (c.a[1] + c.b[1]), 0.5 * (c.a[2] + c.b[2]),
                       0.5 * core::dist(c.a, c.b)};
  const double pad = c.radius + 2.0 * (c.radius * kSphereBand + kSphereBandMm + maxLeafSize_);
  long long lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    lo[k] = static_cast<long long>(std::floor((std::min(c.a[k], c.b[k]) - pad) / gridCell_));
    hi[k] = static_cast<long long>(std::floor((std::max(c.a[k], c.b[k]) + pad) / gridCell_));
  }
  for (long long i = lo[0]; i <= hi[0]; ++i)
    for (long long j = lo[1]; j <= hi[1]; ++j)
      for (long long k = lo[2]; k <= hi[2]; ++k) erodedGrid_[cellKey(i, j, k)].push_back(id);
}

}  // namespace tetdrill::render
