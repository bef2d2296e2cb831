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

}  // namespace
