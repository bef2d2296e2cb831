// SPDX-License-Identifier: AGPL-3.0-or-later
// The guard of SmoothProjector::move (what renderers cache smooth corners by, issue 16), after
// random strokes: a later capsule whose signed distance at the exact vertex exceeds the guard
// leaves the result bit for bit as a projector built from scratch with all capsules gives it;
// every finite guard is within guardBound() (the reach renderers ask the collision thread for);
// and the guard is tight (some results within it change, most are kept).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;

namespace {

TEST(SmoothGuard, RandomStrokesKeepWhatTheGuardSaysAndStayWithinTheBound) {
  std::size_t kept = 0, dropped = 0, changedWithin = 0;
  for (const unsigned seed : {3u, 17u, 99u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    tc::ErosionParams params;
    params.dMax = 5;
    tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
    // A wandering stroke into the top face, radius 0.8 to 1.6 mm.
    std::vector<tc::Capsule> caps;
    tc::Vec3 at{3.0 * u(rng), 3.0 * u(rng), 5.0};
    for (int i = 0; i < 12; ++i) {
      const tc::Vec3 next{at[0] + 0.8 * u(rng), at[1] + 0.8 * u(rng),
                          std::clamp(at[2] + 0.4 * u(rng) - 0.15, 2.5, 5.2)};
      caps.push_back({at, next, 1.2 + 0.4 * u(rng)});
      hm.erode(caps.back());
      at = next;
    }
    const tc::SurfaceMesh exact = hm.visibleSurface();
    std::vector<std::uint32_t> rootOf(exact.points.size() / 3, tc::kNoTet);
    for (std::size_t t = 0; t < exact.triangles.size(); ++t) {
      for (const std::uint32_t v : exact.triangles[t]) rootOf[v] = exact.rootId[t];
    }
    const tc::SmoothProjector old(hm, caps);
    // Later capsules: the stroke going on, and random ones over the cut.
    for (int n = 0; n < 4; ++n) {
      const tc::Vec3 a{at[0] + 2.0 * u(rng), at[1] + 2.0 * u(rng), 4.0 + u(rng)};
      const tc::Vec3 b{a[0] + u(rng), a[1] + u(rng), a[2] + 0.5 * u(rng)};
      const tc::Capsule later{a, b, 1.0 + 0.5 * u(rng)};
      std::vector<tc::Capsule> all = caps;
      all.push_back(later);
      const tc::SmoothProjector fresh(hm, all);
      ASSERT_EQ(old.band(), fresh.band());
      for (std::size_t v = 0; v < rootOf.size(); ++v) {
        if (rootOf[v] == tc::kNoTet) continue;
        const tc::Vec3 p{exact.points[3 * v], exact.points[3 * v + 1], exact.points[3 * v + 2]};
        const tc::SurfaceConstraint c = old.constraintOf(rootOf[v], old.snapBary(rootOf[v], p));
        tc::Vec3 x = p, y = p;
        double guard = 0.0;
        old.move(x, c, false, &guard);
        fresh.move(y, c, false);
        if (std::isfinite(guard)) {
          ASSERT_LE(guard, old.guardBound()) << "vertex " << v;
        }
        if (tc::SmoothProjector::capsuleDistance(p, later) > guard) {
          ++kept;
          ASSERT_EQ(x, y) << "seed " << seed << " vertex " << v << " capsule " << n;
        } else {
          ++dropped;
          changedWithin += x != y;
        }
      }
    }
  }
  std::printf("guard: %zu results kept, %zu dropped (%zu of them changed)\n", kept, dropped,
              changedWithin);
  EXPECT_GT(changedWithin, 0u);
  EXPECT_GT(kept, 5 * dropped);
  // Tight: most of what it drops does change (81 % here).
  EXPECT_GT(3 * changedWithin, 2 * dropped);
}

// SweptBoundary skips capsules by a bound (midpoint distance minus half length and radius): the
// signed distance, its gradient and the near list must stay those of the plain scan over every
// capsule (ascending, the first minimum on ties), bit for bit. A dense straight plunge (a
// capsule every 0.024 mm, as a 250 Hz device gives) and a wobbly one with varying radius.
TEST(SmoothGuard, SweptBoundarySkipsOnlyWhatThePlainScanWouldNotPick) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const bool wobble : {false, true}) {
    std::vector<tc::Capsule> caps;
    tc::Vec3 at{20.0, 1.0, -3.0};
    for (int i = 0; i < 600; ++i) {
      tc::Vec3 next{at[0] - 0.024, at[1], at[2]};
      double r = 2.0;
      if (wobble) {
        next = {at[0] - 0.024 + 0.01 * u(rng), at[1] + 0.01 * u(rng), at[2] + 0.01 * u(rng)};
        r = 2.0 + 0.3 * u(rng);
      }
      caps.push_back({at, next, r});
      at = next;
    }
    const double reach = 0.15;
    const tc::SweptBoundary swept(caps, reach);
    std::size_t near = 0;
    for (int n = 0; n < 4000; ++n) {
      // Points around the cut's wall and ends, some inside.
      const double s = 20.0 - 15.0 * (0.5 + 0.5 * u(rng)) - 0.2;
      const double ang = 3.14159265358979 * u(rng);
      const double rad = 2.0 + 0.5 * u(rng);
      const tc::Vec3 p{s, 1.0 + rad * std::cos(ang), -3.0 + rad * std::sin(ang)};
      double best = std::numeric_limits<double>::infinity();
      tc::Vec3 bestDir{0.0, 0.0, 1.0};
      std::vector<std::uint32_t> within;
      const double extra = 2.0 * reach * (0.5 + 0.5 * u(rng));
      for (std::uint32_t id = 0; id < caps.size(); ++id) {
        const tc::Capsule& c = caps[id];
        const tc::Vec3 ab = tc::sub(c.b, c.a);
        const double l2 = tc::norm2(ab);
        double t = 0.0;
        if (l2 > 0) t = std::clamp(tc::dot(tc::sub(p, c.a), ab) / l2, 0.0, 1.0);
        const tc::Vec3 q = tc::add(c.a, tc::scale(ab, t));
        const double d = tc::dist(p, q) - c.radius;
        ASSERT_EQ(d, tc::SmoothProjector::capsuleDistance(p, c));
        if (d <= reach + extra + 1e-9) within.push_back(id);
        if (d < best) {
          best = d;
          const tc::Vec3 v = tc::sub(p, q);
          bestDir = tc::scale(v, 1.0 / tc::norm(v));
        }
      }
      double sd = 0.0;
      tc::Vec3 g{};
      const bool found = swept.signedDistance(p, sd, &g);
      ASSERT_EQ(found, best <= reach) << n;
      std::vector<std::uint32_t> ids;
      double sd2 = 0.0;
      ASSERT_EQ(swept.nearCapsules(p, extra, ids, sd2), found) << n;
      if (!found) continue;
      ++near;
      ASSERT_EQ(sd, best) << n;
      ASSERT_EQ(sd2, best) << n;
      for (int d = 0; d < 3; ++d) ASSERT_EQ(g[d], bestDir[d]) << n;
      ASSERT_EQ(ids, within) << n;
    }
    EXPECT_GT(near, 500u);  // the test looks at points near the boundary
  }
}

}  // namespace
