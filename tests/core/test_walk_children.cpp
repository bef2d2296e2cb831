// SPDX-License-Identifier: AGPL-3.0-or-later
// The per-children shortcuts of the frontier walk (issue 10, core/src/erosion_children.h):
//  - skipMask leaves the 6 midpoints untested when the node's corners clear the sweep skip's
//    half-space by skipClearance: its mask must be bit for bit the one that tests every point,
//    on nodes whose corners lie at, just above (within rounding) and well above the boundary;
//    the sample must hold nodes where the full test skips children, and nodes that the
//    clearance sends to the full test, or it proves nothing;
//  - centroidDist2 over a subset of the children gives, for each of them, exactly
//    segDist2(tool, centroid(its corners)) (the centroid rule's own numbers) and leaves the
//    others alone.
// Whole strokes (the walk with both, against the full reference walk) are in
// test_incremental_erosion.cpp and test_plane_settle.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "erosion_children.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;
namespace fr = core::hierarchy::frontier;
using core::Vec3;

std::array<Vec3, 10> nodePoints(const std::array<Vec3, 4>& p) {
  std::array<Vec3, 10> pts;
  for (int k = 0; k < 4; ++k) pts[k] = p[k];
  for (int e = 0; e < 6; ++e) pts[4 + e] = core::mid(p[fr::kEdges[e][0]], p[fr::kEdges[e][1]]);
  return pts;
}

Vec3 unit(const Vec3& v) { return core::scale(v, 1.0 / std::sqrt(core::dot(v, v))); }

TEST(WalkChildren, SkipMaskClearanceKeepsTheFullMask) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double coordBound = 60.0;  // every point below lies within it
  std::uint64_t skipping = 0, nearBoundary = 0, cleared = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    hc::SweepSkip skip;
    skip.mode = hc::SweepSkip::Mode::kHalfSpace;
    skip.c = {20.0 * u(rng), 20.0 * u(rng), 20.0 * u(rng)};
    skip.n = unit({u(rng), u(rng), u(rng)});
    skip.h = 0.5 * u(rng);
    // A node of edge ~50 um to 2 mm whose corners are at heights h + offset: on the boundary,
    // within rounding of it, a little above, or anywhere around it.
    const double size = std::ldexp(0.05, static_cast<int>(rng() % 6));
    const Vec3 base = core::add(skip.c, core::scale(skip.n, skip.h));
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) {
      Vec3 q = {base[0] + size * u(rng), base[1] + size * u(rng), base[2] + size * u(rng)};
      const double hq = skip.height(q);
      double off = 0.0;
      // One trial in 4 lifts the whole node above the boundary (the walk's usual case).
      switch (trial % 4 == 0 ? 4 : rng() % 4) {
        case 0:
          off = 0.0;
          break;
        case 1:
          off = 1e-14 * std::abs(u(rng));
          break;
        case 2:
          off = std::ldexp(std::abs(u(rng)), -static_cast<int>(rng() % 40));
          break;
        case 3:
          off = size * u(rng);
          break;
        default:
          off = 1e-6 + size * std::abs(u(rng));
          break;
      }
      q = core::add(q, core::scale(skip.n, skip.h + off - hq));
      p[k] = q;
    }
    const std::array<Vec3, 10> pts = nodePoints(p);
    const double clear = fr::skipClearance(skip, coordBound);
    const std::uint32_t fast = fr::skipMask(skip, clear, pts);
    const std::uint32_t full = fr::skipMask(skip, std::numeric_limits<double>::infinity(), pts);
    ASSERT_EQ(fast, full) << "trial " << trial;
    skipping += full != 0;
    bool allAbove = true, allClear = true;
    for (int k = 0; k < 4; ++k) {
      allAbove = allAbove && skip.height(p[k]) > skip.h;
      allClear = allClear && skip.height(p[k]) > skip.h + clear;
    }
    nearBoundary += allAbove && !allClear;  // the clearance sends it to the full test
    cleared += allClear;
  }
  EXPECT_GT(skipping, 1000u);
  EXPECT_GT(nearBoundary, 1000u);
  EXPECT_GT(cleared, 1000u);
}

TEST(WalkChildren, SkipMaskWithoutHalfSpaceSkipsNothing) {
  hc::SweepSkip skip;  // kNone
  const std::array<Vec3, 4> p = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  EXPECT_EQ(fr::skipMask(skip, 0.0, nodePoints(p)), 0u);
  skip.mode = hc::SweepSkip::Mode::kHalfSpace;
  skip.n = {0, 0, 1};
  skip.h = 2.0;  // the whole node is in the half-space
  EXPECT_EQ(fr::skipMask(skip, fr::skipClearance(skip, 1.0), nodePoints(p)), 0xFFu);
}

TEST(WalkChildren, CentroidDistancesOfASubsetAreTheCentroidRules) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    core::Capsule cap{{3 * u(rng), 3 * u(rng), 3 * u(rng)},
                      {3 * u(rng), 3 * u(rng), 3 * u(rng)},
                      0.5 + std::abs(u(rng))};
    if (trial % 7 == 0) cap.b = cap.a;  // a sphere
    const hc::CapsuleQuery tool(cap);
    std::array<Vec3, 4> p;
    for (auto& q : p) q = {2 * u(rng), 2 * u(rng), 2 * u(rng)};
    const std::array<Vec3, 10> pts = nodePoints(p);
    const auto which = static_cast<std::uint32_t>(rng() & 0xFFu);
    const double kUntouched = -7.0;
    std::array<double, 8> g2, gx, gy, gz;
    g2.fill(kUntouched);
    gx.fill(kUntouched);
    gy.fill(kUntouched);
    gz.fill(kUntouched);
    fr::centroidDist2(tool, pts, which, g2, gx, gy, gz);
    for (int c = 0; c < 8; ++c) {
      if (!(which >> c & 1u)) {
        EXPECT_EQ(g2[c], kUntouched);
        EXPECT_EQ(gx[c], kUntouched);
        continue;
      }
      std::array<Vec3, 4> cp;
      for (int k = 0; k < 4; ++k) cp[k] = pts[fr::kChildPoint[c][k]];
      const Vec3 g = hc::centroid(cp);
      ASSERT_EQ(g2[c], hc::segDist2(tool, g)) << "trial " << trial << " child " << c;
      ASSERT_EQ(gx[c], g[0]);
      ASSERT_EQ(gy[c], g[1]);
      ASSERT_EQ(gz[c], g[2]);
    }
  }
}

}  // namespace
}  // namespace tetdrill
