// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool contact (§3.2) against brute force over every visible face, on random configurations with
// fixed seeds; primitives against independent oracles; the no-tunnelling property of passive
// points.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tetdrill/core/contact.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::core {
namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dist(const Vec3& a, const Vec3& b) {
  const Vec3 d = sub(a, b);
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}
Vec3 lerp(const Vec3& a, const Vec3& b, double t) {
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}
Vec3 randomPoint(std::mt19937& rng, double e) {
  std::uniform_real_distribution<double> u(-e, e);
  return {u(rng), u(rng), u(rng)};
}

ContactTriangle tri(const Vec3& a, const Vec3& b, const Vec3& c, std::uint32_t root = 0) {
  SurfaceMesh s;
  s.points = {a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]};
  s.triangles = {{0, 1, 2}};
  s.rootId = {root};
  std::vector<ContactTriangle> out;
  appendContactTriangles(s, out);
  return out.at(0);
}

// Random "border roots": small tets scattered in a box, each contributing its 4 outward faces.
struct RandomScene {
  std::vector<Aabb> boxes;
  std::vector<std::vector<ContactTriangle>> tris;
};

RandomScene makeScene(std::mt19937& rng, std::uint32_t n, double extent) {
  RandomScene sc;
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  for (std::uint32_t r = 0; r < n; ++r) {
    const Vec3 c = randomPoint(rng, extent);
    std::array<Vec3, 4> v;
    for (auto& p : v) p = {c[0] + jitter(rng), c[1] + jitter(rng), c[2] + jitter(rng)};
    if (signedVolume(v[0], v[1], v[2], v[3]) < 0) std::swap(v[0], v[1]);
    Aabb b{v[0], v[0]};
    for (const auto& p : v)
      for (int d = 0; d < 3; ++d) {
        b.lo[d] = std::min(b.lo[d], p[d]);
        b.hi[d] = std::max(b.hi[d], p[d]);
      }
    sc.boxes.push_back(b);
    // Outward faces of a positive tet (face k opposite vertex k).
    std::vector<ContactTriangle> t;
    t.push_back(tri(v[1], v[2], v[3], r));
    t.push_back(tri(v[0], v[3], v[2], r));
    t.push_back(tri(v[0], v[1], v[3], r));
    t.push_back(tri(v[0], v[2], v[1], r));
    sc.tris.push_back(t);
  }
  return sc;
}

std::vector<const ContactTriangle*> allTriangles(const BorderSurface& s) {
  std::vector<const ContactTriangle*> all;
  for (std::uint32_t r = 0; r < s.numRoots(); ++r)
    for (const auto& t : s.triangles(r)) all.push_back(&t);
  return all;
}

TEST(ContactPrimitives, ClosestPointMatchesDenseBarycentricSearch) {
  std::mt19937 rng(7);
  for (int it = 0; it < 300; ++it) {
    const Vec3 a = randomPoint(rng, 3), b = randomPoint(rng, 3), c = randomPoint(rng, 3);
    const Vec3 p = randomPoint(rng, 6);
    const Vec3 q = closestPointOnTriangle(p, a, b, c);
    double best = 1e300;
    const int n = 120;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        const Vec3 x = {a[0] + u * (b[0] - a[0]) + v * (c[0] - a[0]),
                        a[1] + u * (b[1] - a[1]) + v * (c[1] - a[1]),
                        a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2])};
        best = std::min(best, dist(p, x));
      }
    EXPECT_LE(dist(p, q), best + 1e-9) << it;
    EXPECT_GE(dist(p, q), best - 0.12) << it;  // the grid is ~1/120 of the edges
  }
}

TEST(ContactPrimitives, SegmentHitMatchesSignedVolumeOracle) {
  std::mt19937 rng(8);
  int hits = 0;
  for (int it = 0; it < 3000; ++it) {
    const Vec3 a = randomPoint(rng, 3), b = randomPoint(rng, 3), c = randomPoint(rng, 3);
    const Vec3 p = randomPoint(rng, 4), q = randomPoint(rng, 4);
    // Oracle: p and q on opposite sides of the plane, and the line pq passes the three edges
    // with the same orientation (signs of the tets (p,q,edge)).
    const double sp = signedVolume(a, b, c, p), sq = signedVolume(a, b, c, q);
    const double e0 = signedVolume(p, q, a, b), e1 = signedVolume(p, q, b, c),
                 e2 = signedVolume(p, q, c, a);
    const bool want =
        (sp > 0) != (sq > 0) && ((e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0));
    double s = -1;
    const bool got = segmentHitsTriangle(p, q, tri(a, b, c), s);
    EXPECT_EQ(got, want) << it;
    if (got) {
      ++hits;
      EXPECT_GE(s, 0.0);
      EXPECT_LE(s, 1.0);
      // The crossing lies on the plane.
      EXPECT_NEAR(signedVolume(a, b, c, lerp(p, q, s)), 0.0, 1e-9);
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(Contact, ActiveContactMatchesBruteForceOnRandomScenes) {
  for (unsigned seed : {11u, 12u, 13u}) {
    std::mt19937 rng(seed);
    RandomScene sc = makeScene(rng, 300, 15.0);
    BorderSurface surface(sc.boxes, 2.0);
    for (std::uint32_t r = 0; r < sc.tris.size(); ++r) surface.setRootTriangles(r, sc.tris[r]);
    // Remove a third again (incremental border changes).
    for (std::uint32_t r = 0; r < sc.tris.size(); r += 3) surface.setRootTriangles(r, {});
    const auto all = allTriangles(surface);
    ContactDetector det;
    Tool tool(ToolParams{1.5});
    int contacts = 0;
    for (int it = 0; it < 400; ++it) {
      const Vec3 c = randomPoint(rng, 16.0);
      tool.resetPose(c, {0, 0, 1});
      const ActiveContact& got = det.query(surface, tool).active;
      const double r = tool.burrRadius();
      const ActiveContact want = activeContactAgainst(c, r, 2.0 * r, all);
      ASSERT_EQ(got.inContact, want.inContact) << "seed " << seed << " it " << it;
      EXPECT_EQ(tool.samples()[0].interacting, want.inContact);
      if (!want.inContact) continue;
      ++contacts;
      EXPECT_NEAR(got.depth, want.depth, 1e-12);
      EXPECT_NEAR(got.distance, want.distance, 1e-12);
      EXPECT_EQ(got.root, want.root);
      // Depth is radius minus the distance to the surface when outside; direction points to the
      // closest point.
      if (!got.centreInside) {
        EXPECT_NEAR(got.depth, r - dist(c, got.closestPoint), 1e-12);
        const Vec3 d = sub(got.closestPoint, c);
        const double n = dist(got.closestPoint, c);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(got.direction[k], d[k] / n, 1e-9);
      }
    }
    EXPECT_GT(contacts, 20) << "seed " << seed;
  }
}

TEST(Contact, BruteForceOracleIsTheTrueMinimumDistance) {
  // The shared oracle itself: its distance is the minimum over every face, computed independently.
  std::mt19937 rng(21);
  RandomScene sc = makeScene(rng, 50, 6.0);
  std::vector<const ContactTriangle*> all;
  for (auto& v : sc.tris)
    for (auto& t : v) all.push_back(&t);
  for (int it = 0; it < 200; ++it) {
    const Vec3 c = randomPoint(rng, 8.0);
    double best = 1e300;
    for (const auto* t : all)
      best = std::min(best, dist(c, closestPointOnTriangle(c, t->a, t->b, t->c)));
    const ActiveContact a = activeContactAgainst(c, 100.0, 1e9, all);
    ASSERT_TRUE(a.inContact);
    EXPECT_DOUBLE_EQ(a.distance, best);
  }
}

TEST(Contact, PassiveSegmentsMatchBruteForceFirstHit) {
  std::mt19937 rng(31);
  RandomScene sc = makeScene(rng, 250, 12.0);
  BorderSurface surface(sc.boxes, 1.7);
  for (std::uint32_t r = 0; r < sc.tris.size(); ++r) surface.setRootTriangles(r, sc.tris[r]);
  const auto all = allTriangles(surface);
  int hits = 0;
  std::vector<std::uint32_t> cand;
  for (int it = 0; it < 2000; ++it) {
    const Vec3 p = randomPoint(rng, 13.0);
    const Vec3 q = lerp(p, randomPoint(rng, 13.0), 0.3);
    Aabb box;
    for (int d = 0; d < 3; ++d) {
      box.lo[d] = std::min(p[d], q[d]);
      box.hi[d] = std::max(p[d], q[d]);
    }
    surface.candidates(box, cand);
    std::vector<const ContactTriangle*> near;
    for (auto r : cand)
      for (const auto& t : surface.triangles(r)) near.push_back(&t);
    double s1 = 0, s2 = 0;
    const ContactTriangle *h1 = nullptr, *h2 = nullptr;
    const bool g = firstSegmentHit(p, q, near, s1, h1);
    const bool w = firstSegmentHit(p, q, all, s2, h2);
    ASSERT_EQ(g, w) << it;
    if (g) {
      ++hits;
      EXPECT_EQ(s1, s2);
      EXPECT_EQ(h1->root, h2->root);
    }
  }
  EXPECT_GT(hits, 50);
}

TEST(Contact, FastPassivePointDoesNotTunnelThroughAThinWall) {
  // A 3 mm wall (two faces back to back) in the plane z = 0; the shaft sweeps through it in one
  // collision step of 20 mm.
  std::vector<Aabb> boxes{Aabb{{-10, -10, -3.0}, {10, 10, 0.0}}};
  BorderSurface surface(boxes, 2.0);
  std::vector<ContactTriangle> wall{tri({-10, -10, 0}, {10, -10, 0}, {10, 10, 0}),
                                    tri({-10, -10, 0}, {10, 10, 0}, {-10, 10, 0}),
                                    tri({-10, -10, -3.0}, {10, 10, -3.0}, {10, -10, -3.0}),
                                    tri({-10, -10, -3.0}, {-10, 10, -3.0}, {10, 10, -3.0})};
  surface.setRootTriangles(0, wall);
  ToolParams tp;
  tp.burrRadiusMm = 1.0;
  tp.shaftLengthMm = 10.0;
  Tool tool(tp);
  ContactDetector det;
  // Shaft horizontal (along x) above the wall, then moved 20 mm down in one step.
  tool.resetPose({-8, 0, 10}, {1, 0, 0});
  det.query(surface, tool);
  tool.setPose({-8, 0, -10}, {1, 0, 0});
  const ContactResult& res = det.query(surface, tool);
  ASSERT_FALSE(res.passive.empty());
  for (const auto& pc : res.passive) {
    EXPECT_NEAR(pc.normal[2], 1.0, 1e-12);  // the top face was crossed first
    EXPECT_NEAR(pc.depth, -tool.samples()[pc.sample].position[2], 1e-9);
    EXPECT_TRUE(tool.samples()[pc.sample].interacting);
  }
  // The contact stays while the point is behind the face (i-flag), and is released once it is back.
  tool.setPose({-8, 0, -1}, {1, 0, 0});
  EXPECT_FALSE(det.query(surface, tool).passive.empty());
  tool.setPose({-8, 0, 5}, {1, 0, 0});
  EXPECT_TRUE(det.query(surface, tool).passive.empty());
  for (std::size_t i = 1; i < tool.samples().size(); ++i)
    EXPECT_FALSE(tool.samples()[i].interacting);
}

TEST(Tool, SamplePointsLieOnTheShaftSurface) {
  ToolParams tp;
  tp.burrRadiusMm = 2.5;
  Tool tool(tp);
  tool.resetPose({1, 2, 3}, {0, 3, 4});
  const auto& s = tool.samples();
  ASSERT_GT(s.size(), 8u);
  EXPECT_TRUE(s[0].active);
  EXPECT_DOUBLE_EQ(s[0].radius, 2.5);
  const Vec3 ax{0, 0.6, 0.8};
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_FALSE(s[i].active);
    const Vec3 d = sub(s[i].position, {1, 2, 3});
    const double along = d[0] * ax[0] + d[1] * ax[1] + d[2] * ax[2];
    const double radial2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along;
    EXPECT_GT(along, 0.0);
    EXPECT_LE(along, tp.shaftLengthMm + 1e-9);
    EXPECT_NEAR(std::sqrt(radial2), tool.params().shaftRadiusMm, 1e-9);
  }
  const Capsule c = tool.sweptBurr();
  EXPECT_EQ(c.a, c.b);
  EXPECT_THROW(Tool(ToolParams{0.4}), InputError);
  EXPECT_THROW(Tool(ToolParams{5.1}), InputError);
}

// With the real erosion engine: the incremental border surface equals a rebuilt one, and contact
// equals brute force over HierarchicalMesh::visibleSurface().
TEST(Contact, IncrementalBorderSurfaceOnErodedCube) {
  HierarchicalMesh mesh(makeCube12(10.0), ErosionParams{4});
  BorderSurface surface = BorderSurface::fromMesh(mesh);
  EXPECT_EQ(surface.numBorderRoots(), 12u);
  std::mt19937 rng(41);
  ContactDetector det;
  Tool tool(ToolParams{1.5});
  for (int step = 0; step < 12; ++step) {
    const Vec3 a = randomPoint(rng, 5.0);
    const Vec3 b = lerp(a, randomPoint(rng, 5.0), 0.3);
    const StepResult res = mesh.erode(Capsule{a, b, 1.5});
    surface.update(mesh, res.changedRoots);
    BorderSurface fresh = BorderSurface::fromMesh(mesh);
    const SurfaceMesh vis = mesh.visibleSurface();
    std::vector<ContactTriangle> visTris;
    appendContactTriangles(vis, visTris);
    std::vector<const ContactTriangle*> all;
    for (const auto& t : visTris) all.push_back(&t);
    std::size_t incCount = 0;
    for (std::uint32_t r = 0; r < surface.numRoots(); ++r) {
      EXPECT_EQ(surface.triangles(r).size(), fresh.triangles(r).size()) << "root " << r;
      EXPECT_EQ(surface.hash().contains(r), mesh.isBorderRoot(r) && !surface.triangles(r).empty());
      incCount += surface.triangles(r).size();
    }
    EXPECT_EQ(incCount, visTris.size());
    for (int q = 0; q < 60; ++q) {
      const Vec3 c = randomPoint(rng, 7.0);
      tool.resetPose(c, {0, 0, 1});
      const ActiveContact got = det.query(surface, tool).active;
      const ActiveContact want = activeContactAgainst(c, 1.5, 3.0, all);
      ASSERT_EQ(got.inContact, want.inContact) << step << "/" << q;
      if (got.inContact) {
        EXPECT_NEAR(got.distance, want.distance, 1e-9);
        EXPECT_NEAR(got.depth, want.depth, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace tetdrill::core
