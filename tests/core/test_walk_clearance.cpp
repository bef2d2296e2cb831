// SPDX-License-Identifier: AGPL-3.0-or-later
// The frontier walk's inherited sweep-skip clearance (issue 10, core/src/erosion_children.h,
// skipMask's `cleared`): below a node whose 4 corners clear the skip half-space by
// skipClearance, the walk computes no skip mask, taking it to be 0. That holds when every point
// of every descendant (each computed as the walk does, by rounded midpoints, level after level)
// tests above the half-space: checked here on random nodes whose corners clear it just barely
// and by more, down 8 levels. The same check with a clearance of 0 must find points at or below
// the boundary, or the sample says nothing about the margin.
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

struct Walked {
  std::uint64_t nodes = 0;
  std::uint64_t low = 0;     // descendants' points at or below the boundary
  std::uint64_t masked = 0;  // descendants with a nonzero full mask
};

// Descends from the node with corners p to `levels` more levels, into 2 random children per
// level (all 8 are checked), as the walk computes their points.
void descend(const hc::SweepSkip& skip, const std::array<Vec3, 4>& p, int levels,
             std::mt19937_64& rng, Walked& w) {
  const std::array<Vec3, 10> pts = nodePoints(p);
  for (int k = 4; k < 10; ++k) w.low += !(skip.height(pts[k]) > skip.h);
  const double all = std::numeric_limits<double>::infinity();
  if (levels == 0) return;
  const int pick0 = static_cast<int>(rng() % 8), pick1 = static_cast<int>(rng() % 8);
  for (int c = 0; c < 8; ++c) {
    std::array<Vec3, 4> cp;
    for (int k = 0; k < 4; ++k) cp[k] = pts[fr::kChildPoint[c][k]];
    ++w.nodes;
    w.masked += fr::skipMask(skip, all, nodePoints(cp)) != 0;
    if (c == pick0 || c == pick1) descend(skip, cp, levels - 1, rng, w);
  }
}

// Random nodes whose corners lie above the half-space by `scale` times the clearance (a little
// more for some); returns what their descendants gave, for the nodes skipMask clears.
Walked clearedNodes(double scale, std::uint64_t& clearedCount) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double coordBound = 60.0;
  Walked w;
  clearedCount = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    hc::SweepSkip skip;
    skip.mode = hc::SweepSkip::Mode::kHalfSpace;
    skip.c = {20.0 * u(rng), 20.0 * u(rng), 20.0 * u(rng)};
    skip.n = unit({u(rng), u(rng), u(rng)});
    skip.h = 0.5 * u(rng);
    const double clear = fr::skipClearance(skip, coordBound);
    const double size = std::ldexp(0.05, static_cast<int>(rng() % 6));
    const Vec3 base = core::add(skip.c, core::scale(skip.n, skip.h));
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) {
      Vec3 q = {base[0] + size * u(rng), base[1] + size * u(rng), base[2] + size * u(rng)};
      // Just above the clearance (the edge of the rule), or anywhere up to 3 times it.
      const double off =
          (trial % 2 == 0 ? 1.0 + 1e-6 * std::abs(u(rng)) : 1.0 + 2.0 * std::abs(u(rng))) * scale *
          clear;
      q = core::add(q, core::scale(skip.n, skip.h + off - skip.height(q)));
      p[k] = q;
    }
    // The walk's rule with the clearance scaled (scale 1: skipMask's own).
    bool above = true;
    for (int k = 0; k < 4; ++k) above = above && skip.height(p[k]) > skip.h + scale * clear;
    if (scale == 1.0) {
      bool cleared = false;
      const std::uint32_t mask = fr::skipMask(skip, clear, nodePoints(p), cleared);
      EXPECT_EQ(cleared, above) << "trial " << trial;
      if (cleared) {
        EXPECT_EQ(mask, 0u) << "trial " << trial;
      }
    }
    if (!above) continue;
    ++clearedCount;
    descend(skip, p, 8, rng, w);
  }
  return w;
}

TEST(WalkClearance, BelowAClearedNodeEveryPointTestsAboveTheHalfSpace) {
  std::uint64_t cleared = 0;
  const Walked w = clearedNodes(1.0, cleared);
  EXPECT_GT(cleared, 2000u);
  EXPECT_GT(w.nodes, 1000000u);
  EXPECT_EQ(w.low, 0u);
  EXPECT_EQ(w.masked, 0u);
}

TEST(WalkClearance, WithoutTheClearanceSomePointsFallBelow) {
  // Corners barely above the boundary (a clearance of 1e-9 of skipClearance's: within the
  // rounding of the heights): their descendants' midpoints do fall at or below it, which the
  // check above would catch.
  std::uint64_t cleared = 0;
  const Walked w = clearedNodes(1e-9, cleared);
  EXPECT_GT(cleared, 100u);
  EXPECT_GT(w.low, 0u);
}

TEST(WalkClearance, NoHalfSpaceClearsEveryNode) {
  hc::SweepSkip skip;  // kNone
  const std::array<Vec3, 4> p = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  bool cleared = false;
  EXPECT_EQ(fr::skipMask(skip, 0.0, nodePoints(p), cleared), 0u);
  EXPECT_TRUE(cleared);
  skip.mode = hc::SweepSkip::Mode::kHalfSpace;
  skip.n = {0, 0, 1};
  skip.h = 2.0;  // the whole node is in the half-space: nothing is cleared
  EXPECT_EQ(fr::skipMask(skip, fr::skipClearance(skip, 1.0), nodePoints(p), cleared), 0xFFu);
  EXPECT_FALSE(cleared);
}

}  // namespace
}  // namespace tetdrill
