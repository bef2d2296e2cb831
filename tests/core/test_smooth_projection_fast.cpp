// SPDX-License-Identifier: AGPL-3.0-or-later
// The fast paths of one smooth projection (issue 16: SmoothProjector::move, what renderers run
// per new corner) against a slow oracle: the plain rule written out here as the projection was
// before them (every capsule scanned at every evaluated point, the gradient's component in the
// free space summed over the basis). Position, return value and guard must be the same bits, on
// random strokes (straight ones as the render bench drills, and wandering ones), for free
// vertices and vertices held to one or two planes. The fast paths: each evaluation after the
// first skips the capsules whose distance at the start, less the distance moved, is above the
// start's nearest capsule's value there; the free space of a free vertex is taken as the axes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "smooth_surface_internal.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;

namespace {

using tc::Vec3;

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The plain signed distance: every capsule in order, the first minimum, none beyond `reach`.
struct Oracle {
  std::vector<tc::Capsule> caps;
  double reach = 0.0;
  double band = 0.0;

  bool distance(const Vec3& x, double& f, Vec3* g) const {
    double best = std::numeric_limits<double>::infinity();
    Vec3 dir{0.0, 0.0, 1.0};
    for (const tc::Capsule& c : caps) {
      const Vec3 ab = tc::sub(c.b, c.a);
      const double l2 = tc::norm2(ab);
      double t = 0.0;
      if (l2 > 0) t = std::clamp(tc::dot(tc::sub(x, c.a), ab) / l2, 0.0, 1.0);
      const Vec3 q = tc::add(c.a, tc::scale(ab, t));
      const double d = tc::dist(x, q) - c.radius;
      if (d < best) {
        best = d;
        const Vec3 v = tc::sub(x, q);
        const double n = tc::norm(v);
        dir = n > 1e-12 ? tc::scale(v, 1.0 / n) : tc::smooth_detail::perpendicular(ab);
      }
    }
    if (!(best <= reach)) return false;
    f = best;
    if (g) *g = dir;
    return true;
  }

  // Newton steps in p + span(basis), as SweptBoundary::project documents them.
  bool project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove, double* guard,
               double f0, const Vec3& g0) const {
    double worst = -std::numeric_limits<double>::infinity();
    const auto done = [&](bool ok) {
      *guard = std::max(*guard, worst);
      return ok;
    };
    Vec3 x = p;
    bool converged = false;
    for (int iter = 0; iter < 16; ++iter) {
      double f = f0;
      Vec3 g = g0;
      if (iter > 0) {
        const bool near = distance(x, f, &g);
        worst = std::max(worst, (near ? f : reach) + tc::dist(x, p));
        if (!near) return done(false);
      } else {
        worst = std::max(worst, f + tc::dist(x, p));
      }
      if (std::abs(f) < 1e-10) {
        converged = true;
        break;
      }
      Vec3 gt{0.0, 0.0, 0.0};
      for (int k = 0; k < dims; ++k) gt = tc::add(gt, tc::scale(basis[k], tc::dot(g, basis[k])));
      const double gt2 = tc::norm2(gt);
      if (gt2 < 1e-4) return done(false);
      Vec3 step = tc::scale(gt, -f / gt2);
      const double len = tc::norm(step);
      if (len > maxMove) step = tc::scale(step, maxMove / len);
      x = tc::add(x, step);
      if (tc::dist(x, p) > maxMove) return done(false);
    }
    if (!converged) {
      double f = 0.0;
      const bool near = distance(x, f, nullptr);
      worst = std::max(worst, (near ? f : reach) + tc::dist(x, p));
      if (!near || std::abs(f) > 1e-7) return done(false);
    }
    p = x;
    return done(true);
  }

  // SmoothProjector::move's rule.
  bool move(Vec3& p, const tc::SurfaceConstraint& c, bool rimOutside, double* guard) const {
    std::array<Vec3, 3> basis{};
    const int dims = tc::smooth_detail::freeBasis(c, basis);
    if (dims == 0) {
      *guard = -std::numeric_limits<double>::infinity();
      return false;
    }
    const double maxMove = dims == 3 ? 2.0 * band : band;
    double sd = 0.0;
    Vec3 grad{};
    const bool isNear = distance(p, sd, &grad);
    *guard = isNear ? sd : reach;
    if (!isNear || std::abs(sd) > band) return false;
    if (c.planes > 0 && sd > 0 && !rimOutside) return false;
    return project(p, basis, dims, maxMove, guard, sd, grad);
  }
};

Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 v{n(rng), n(rng), n(rng)};
  return tc::scale(v, 1.0 / tc::norm(v));
}

struct Counts {
  std::size_t checked = 0, moved = 0, free = 0;
};

// Points near the swept boundary of `caps` (and some anywhere near it), each with a random
// constraint, through SmoothProjector::move and the oracle.
void compareOnStroke(const tc::HierarchicalMesh& hm, const std::vector<tc::Capsule>& caps,
                     double band, std::mt19937& rng, Counts& counts) {
  const tc::SmoothProjector proj(hm, caps, band);
  const Oracle oracle{caps, proj.swept().reach(), proj.band()};
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, caps.size() - 1);
  for (int i = 0; i < 3000; ++i) {
    const tc::Capsule& c = caps[pick(rng)];
    const Vec3 axis = tc::add(c.a, tc::scale(tc::sub(c.b, c.a), u(rng)));
    // Within a few bands of this capsule's surface, inside or out.
    const double r = c.radius + band * (4.0 * u(rng) - 2.0);
    Vec3 p = tc::add(axis, tc::scale(randomUnit(rng), r));
    tc::SurfaceConstraint con;
    const double kind = u(rng);
    if (kind > 0.6) {
      con.planes = 1;
      con.normal[0] = randomUnit(rng);
    }
    if (kind > 0.85) {
      con.planes = 2;
      con.normal[1] = randomUnit(rng);
    }
    if (kind > 0.97) con.planes = 3;
    const bool rim = u(rng) < 0.5;
    Vec3 fast = p, slow = p;
    double gFast = 0.0, gSlow = 0.0;
    const bool mFast = proj.move(fast, con, rim, &gFast);
    const bool mSlow = oracle.move(slow, con, rim, &gSlow);
    ASSERT_EQ(mFast, mSlow) << "point " << i;
    ASSERT_TRUE(sameBits(fast, slow)) << "point " << i << ": " << fast[0] - slow[0] << " "
                                      << fast[1] - slow[1] << " " << fast[2] - slow[2];
    ASSERT_TRUE(sameBits(gFast, gSlow)) << "point " << i << ": guard " << gFast << " " << gSlow;
    ++counts.checked;
    counts.moved += mFast;
    counts.free += mFast && con.planes == 0;
  }
}

TEST(SmoothProjectionFast, SameBitsAsThePlainRuleOnRandomStrokes) {
  tc::ErosionParams params;
  params.dMax = 4;
  const tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  Counts counts;
  for (const unsigned seed : {1u, 2u, 5u, 11u, 23u, 42u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double radius = 1.5 + 0.5 * u(rng);
    const double band = 0.1 + 0.05 * u(rng);
    // A straight stroke in steps of 0.4 radius (as tetdrill-render-bench drills).
    std::vector<tc::Capsule> straight;
    const Vec3 dir = randomUnit(rng);
    Vec3 at{2.0 * u(rng), 2.0 * u(rng), 2.0 * u(rng)};
    for (int i = 0; i < 20; ++i) {
      const Vec3 next = tc::add(at, tc::scale(dir, 0.4 * radius));
      straight.push_back({at, next, radius});
      at = next;
    }
    compareOnStroke(hm, straight, band, rng, counts);
    // A wandering stroke with varying radii, short and zero-length capsules among them.
    std::vector<tc::Capsule> wandering;
    at = {2.0 * u(rng), 2.0 * u(rng), 2.0 * u(rng)};
    for (int i = 0; i < 25; ++i) {
      const double len = i % 7 == 3 ? 0.0 : 0.6 * (1.0 + u(rng));
      const Vec3 next = tc::add(at, tc::scale(randomUnit(rng), len));
      wandering.push_back({at, next, 1.0 + 0.6 * u(rng)});
      at = next;
    }
    compareOnStroke(hm, wandering, band, rng, counts);
  }
  // The comparison must have covered moved vertices, free ones among them.
  EXPECT_GT(counts.moved, counts.checked / 10);
  EXPECT_GT(counts.free, counts.checked / 20);
}

TEST(SmoothProjectionFast, ZeroComponentsKeepTheirSigns) {
  // A capsule along x and vertices whose outward direction has exact zero components, with
  // coordinates that are -0 and +0: the step's zero components decide the sign of the result's.
  tc::ErosionParams params;
  params.dMax = 4;
  const tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  const std::vector<tc::Capsule> caps{{{-1.0, 0.0, 0.0}, {3.0, 0.0, 0.0}, 1.0}};
  const tc::SmoothProjector proj(hm, caps, 0.2);
  const Oracle oracle{caps, proj.swept().reach(), proj.band()};
  std::size_t moved = 0;
  for (const double zero : {0.0, -0.0}) {
    for (const double off : {1.05, 0.93, -1.07, -0.96}) {
      for (const Vec3 p : {Vec3{0.5, zero, off}, Vec3{1.25, off, zero}, Vec3{zero, off, zero}}) {
        Vec3 fast = p, slow = p;
        double gFast = 0.0, gSlow = 0.0;
        const bool mFast = proj.move(fast, tc::SurfaceConstraint{}, false, &gFast);
        const bool mSlow = oracle.move(slow, tc::SurfaceConstraint{}, false, &gSlow);
        ASSERT_EQ(mFast, mSlow);
        ASSERT_TRUE(sameBits(fast, slow))
            << p[0] << " " << p[1] << " " << p[2] << ": " << std::signbit(fast[0])
            << std::signbit(fast[1]) << std::signbit(fast[2]) << " against "
            << std::signbit(slow[0]) << std::signbit(slow[1]) << std::signbit(slow[2]);
        ASSERT_TRUE(sameBits(gFast, gSlow));
        moved += mFast;
      }
    }
  }
  EXPECT_EQ(moved, 24u);
}

}  // namespace
