// SPDX-License-Identifier: AGPL-3.0-or-later
// Smooth cut surfaces (issue 16, core/smooth_surface.h): the ball and the stroke of the issue
// against their exact swept surfaces, the rim, and the mesh checks a 3D-printing slicer makes
// (closed, manifold, oriented, no self-intersections: brute force as the oracle).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tc = tetdrill::core;

namespace {

tc::Vec3 pt(const tc::SurfaceMesh& s, std::uint32_t i) {
  return {s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
}

// Closed and consistently oriented: every directed edge has as many twins (b, a) as copies.
bool closedOriented(const tc::SurfaceMesh& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    const auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != n) return false;
  }
  return true;
}

// The vertices of edges in more than two triangles (the exact surface has a few: two sub-tets
// of material that touch along an edge only).
std::set<std::uint32_t> nonManifoldVertices(const tc::SurfaceMesh& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++undirected[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    }
  }
  std::set<std::uint32_t> v;
  for (const auto& [e, n] : undirected) {
    if (n > 2) v.insert({e.first, e.second});
  }
  return v;
}

std::size_t nonManifoldEdges(const tc::SurfaceMesh& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      ++undirected[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    }
  }
  std::size_t n = 0;
  for (const auto& [e, c] : undirected) n += c > 2;
  return n;
}

// Closed, manifold and oriented: every edge in exactly two triangles, once in each direction.
bool closedManifoldOriented(const tc::SurfaceMesh& s) {
  return closedOriented(s) && nonManifoldEdges(s) == 0;
}

double enclosedVolume(const tc::SurfaceMesh& s) {
  double v = 0.0;
  for (const auto& t : s.triangles) {
    v += tc::dot(pt(s, t[0]), tc::cross(pt(s, t[1]), pt(s, t[2]))) / 6.0;
  }
  return v;
}

double area(const tc::SurfaceMesh& s, std::size_t t) {
  const auto& tr = s.triangles[t];
  return 0.5 * tc::norm(tc::cross(tc::sub(pt(s, tr[1]), pt(s, tr[0])),
                                  tc::sub(pt(s, tr[2]), pt(s, tr[0]))));
}

tc::Vec3 centroid(const tc::SurfaceMesh& s, std::size_t t) {
  const auto& tr = s.triangles[t];
  return tc::scale(tc::add(tc::add(pt(s, tr[0]), pt(s, tr[1])), pt(s, tr[2])), 1.0 / 3.0);
}

// A triangle on the cube's faces (|coordinate| == half for all corners, same coordinate).
bool onCubeFace(const tc::SurfaceMesh& s, std::size_t t, double half) {
  for (int d = 0; d < 3; ++d) {
    bool all = true;
    for (const std::uint32_t v : s.triangles[t]) {
      all = all && std::abs(std::abs(s.points[3 * v + d]) - half) < 1e-9;
    }
    if (all) return true;
  }
  return false;
}

// Segment [p, q] crosses triangle (a, b, c) at a point at least `eps` from `skip` (if any).
bool segmentHitsTriangle(const tc::Vec3& p, const tc::Vec3& q, const tc::Vec3& a, const tc::Vec3& b,
                         const tc::Vec3& c, const tc::Vec3* skip) {
  const tc::Vec3 n = tc::cross(tc::sub(b, a), tc::sub(c, a));
  const double dp = tc::dot(tc::sub(p, a), n);
  const double dq = tc::dot(tc::sub(q, a), n);
  if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == dq) return false;
  const double t = dp / (dp - dq);
  const tc::Vec3 x = tc::lerp(p, q, t);
  const double n2 = tc::norm2(n);
  const double u = tc::dot(tc::cross(tc::sub(b, x), tc::sub(c, x)), n) / n2;
  const double v = tc::dot(tc::cross(tc::sub(c, x), tc::sub(a, x)), n) / n2;
  const double w = 1.0 - u - v;
  const double e = 1e-9;
  if (u < e || v < e || w < e) return false;  // touching an edge is not crossing
  if (skip && tc::dist(x, *skip) < 1e-7) return false;
  return true;
}

// Brute force: pairs of triangles (AABB-pruned) whose edges cross the other's interior.
std::size_t selfIntersections(const tc::SurfaceMesh& s,
                              const std::set<std::uint32_t>& skipAt = {}) {
  const std::size_t n = s.triangles.size();
  std::vector<std::array<double, 6>> box(n);
  for (std::size_t t = 0; t < n; ++t) {
    box[t] = {1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
    for (const std::uint32_t v : s.triangles[t]) {
      for (int d = 0; d < 3; ++d) {
        box[t][2 * d] = std::min(box[t][2 * d], s.points[3 * v + d]);
        box[t][2 * d + 1] = std::max(box[t][2 * d + 1], s.points[3 * v + d]);
      }
    }
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return box[a][0] < box[b][0]; });
  std::size_t hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t A = order[i];
    for (std::size_t j = i + 1; j < n && box[order[j]][0] <= box[A][1]; ++j) {
      const std::size_t B = order[j];
      if (box[B][2] > box[A][3] || box[B][3] < box[A][2] || box[B][4] > box[A][5] ||
          box[B][5] < box[A][4]) {
        continue;
      }
      const auto& ta = s.triangles[A];
      const auto& tb = s.triangles[B];
      int shared = 0;
      std::uint32_t sv = 0;
      for (const auto x : ta) {
        for (const auto y : tb) {
          if (x == y) {
            ++shared;
            sv = x;
          }
        }
      }
      if (shared >= 2) continue;
      bool near = false;
      for (const auto x : ta) near = near || skipAt.count(x);
      for (const auto y : tb) near = near || skipAt.count(y);
      if (near) continue;
      const tc::Vec3 svp = pt(s, sv);
      const tc::Vec3* skip = shared == 1 ? &svp : nullptr;
      bool hit = false;
      for (int k = 0; k < 3 && !hit; ++k) {
        hit = segmentHitsTriangle(pt(s, ta[k]), pt(s, ta[(k + 1) % 3]), pt(s, tb[0]), pt(s, tb[1]),
                                  pt(s, tb[2]), skip) ||
              segmentHitsTriangle(pt(s, tb[k]), pt(s, tb[(k + 1) % 3]), pt(s, ta[0]), pt(s, ta[1]),
                                  pt(s, ta[2]), skip);
      }
      hits += hit;
    }
  }
  return hits;
}

struct BallMetrics {
  double area = 0.0, rms = 0.0, maxDist = 0.0;
  std::size_t faces = 0;
};

BallMetrics ballMetrics(const tc::SurfaceMesh& s, const tc::Vec3& c, double r) {
  BallMetrics m;
  double sum = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const tc::Vec3 x = centroid(s, t);
    if (tc::dist(x, c) > r + 1.0) continue;
    const double a = area(s, t);
    const double d = std::abs(tc::dist(x, c) - r);
    m.area += a;
    sum += a * d * d;
    m.maxDist = std::max(m.maxDist, d);
    ++m.faces;
  }
  m.rms = std::sqrt(sum / m.area);
  return m;
}

TEST(SmoothSurface, BallOfTheIssueMeetsAreaDistanceAndVolume) {
  // tetdrill drill --mesh cube12 --at 0.3,-0.2,0.1 --radius 2 --dmax 5 --smooth-surface
  const tc::Vec3 c{0.3, -0.2, 0.1};
  const double r = 2.0;
  tc::ErosionParams params;
  params.dMax = 5;
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  const tc::Capsule cap{c, c, r};
  hm.erode(cap);
  const tc::SurfaceMesh exact = hm.visibleSurface();
  tc::SmoothSurfaceStats st;
  const tc::SurfaceMesh smooth = tc::smoothSurface(hm, exact, {&cap, 1}, {}, &st);
  const double sphereArea = 4.0 * std::numbers::pi * r * r;
  const BallMetrics e = ballMetrics(exact, c, r);
  const BallMetrics m = ballMetrics(smooth, c, r);
  RecordProperty("exact_area", std::to_string(e.area));
  RecordProperty("smooth_area", std::to_string(m.area));
  RecordProperty("smooth_rms", std::to_string(m.rms));
  std::printf("exact: %zu faces, area %.2f, rms %.4f max %.4f\n", e.faces, e.area, e.rms,
              e.maxDist);
  std::printf("smooth: %zu faces, area %.2f, rms %.5f max %.4f; moved %zu, flipped %zu -> %zu\n",
              m.faces, m.area, m.rms, m.maxDist, st.movedVertices, st.flippedAfterMove,
              st.flippedAtEnd);
  // The exact surface is closed and oriented but has a few non-manifold edges (sub-tets that
  // touch along an edge); the smooth one splits each per material wedge: closed and manifold.
  EXPECT_TRUE(closedOriented(exact));
  const std::size_t exactNonManifold = nonManifoldEdges(exact);
  EXPECT_LE(exactNonManifold, 3u);
  EXPECT_GT(e.area, 1.5 * sphereArea);  // the staircase the issue measured
  EXPECT_NEAR(m.area, sphereArea, 0.05 * sphereArea);
  EXPECT_LE(m.rms, 0.005);
  EXPECT_GT(exactNonManifold, 0u);
  EXPECT_TRUE(closedManifoldOriented(smooth));
  EXPECT_EQ(nonManifoldEdges(smooth), 0u);
  const double remaining = hm.remainingVolumeMm3();
  EXPECT_NEAR(enclosedVolume(exact), remaining, 1e-6 * remaining);
  EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
  // Folds left: only at those edges (two wedges pressed onto one sphere).
  EXPECT_LE(st.flippedAtEnd, exactNonManifold);
  // Known limit: the two wedges at a split edge are pressed onto one sphere and fold into each
  // other there (20 pairs, all at the exact surface's non-manifold vertices); none elsewhere.
  const std::size_t hits = selfIntersections(smooth, nonManifoldVertices(exact));
  const std::size_t all = selfIntersections(smooth);
  std::printf("ball d5: %zu intersecting triangle pairs, %zu away from the split edges\n", all,
              hits);
  EXPECT_EQ(hits, 0u);
  EXPECT_LE(all, 20u);
}

// A groove across the top of cube12: a 1.5 mm burr from x = -7 to 7 at depth 0.7 mm, as 14
// capsules of 1 mm (a swept path: the union matters, not one capsule).
struct Stroke {
  tc::HierarchicalMesh hm;
  std::vector<tc::Capsule> caps;
};

Stroke stroke(int dMax) {
  tc::ErosionParams params;
  params.dMax = dMax;
  Stroke s{tc::HierarchicalMesh(tc::makeCube12(10.0), params), {}};
  for (int i = 0; i < 14; ++i) {
    s.caps.push_back({{-7.0 + i, 0.3, 4.2}, {-6.0 + i, 0.3, 4.2}, 1.5});
    s.hm.erode(s.caps.back());
  }
  return s;
}

// The exact swept surface inside the cube: the cylinder's part below z = 5 over x in [-5, 5].
double strokeExactArea() {
  const double arc = 2.0 * std::numbers::pi - 2.0 * std::acos(0.8 / 1.5);
  return 10.0 * 1.5 * arc;
}

TEST(SmoothSurface, StrokeMeetsAreaBoundAndRimStaysOnTheCube) {
  const Stroke s = stroke(5);
  tc::SmoothSurfaceStats st;
  const tc::SurfaceMesh exact = s.hm.visibleSurface();
  const tc::SurfaceMesh smooth = tc::smoothSurface(s.hm, exact, s.caps, {}, &st);
  double cutExact = 0.0, cutSmooth = 0.0;
  for (std::size_t t = 0; t < exact.triangles.size(); ++t) {
    if (!onCubeFace(exact, t, 5.0)) cutExact += area(exact, t);
  }
  for (std::size_t t = 0; t < smooth.triangles.size(); ++t) {
    if (!onCubeFace(smooth, t, 5.0)) cutSmooth += area(smooth, t);
  }
  const double want = strokeExactArea();
  std::printf(
      "stroke: exact cut area %.2f, smooth %.2f, swept %.2f; moved %zu (rim %zu), "
      "flipped %zu -> %zu\n",
      cutExact, cutSmooth, want, st.movedVertices, st.rimVertices, st.flippedAfterMove,
      st.flippedAtEnd);
  EXPECT_GT(cutExact, 1.2 * want);
  EXPECT_NEAR(cutSmooth, want, 0.05 * want);
  EXPECT_TRUE(closedManifoldOriented(smooth));
  // Known limit: where the groove leaves through the end walls, a sliver of a wall may end with
  // all three corners on the rim circle (coplanar with the wall, inverted, ~0.001 mm^2) when
  // collapsing it would fold a neighbour.
  EXPECT_LE(st.flippedAtEnd, 2u);
  const std::size_t hits = selfIntersections(smooth, nonManifoldVertices(smooth));
  std::printf("stroke d5: %zu intersecting triangle pairs\n", hits);
  EXPECT_LE(hits, 10u);  // known limit: pairs at those slivers (d_max 4: none)
  EXPECT_GT(st.rimVertices, 0u);
  // The rim: nothing stands out of the cube by more than half a limit sub-tet edge.
  const double halfLeaf = 0.5 * 10.0 / 32.0;
  double worst = 0.0;
  for (std::size_t v = 0; v < smooth.points.size() / 3; ++v) {
    const tc::Vec3 p = pt(smooth, static_cast<std::uint32_t>(v));
    worst = std::max(worst, std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}) - 5.0);
  }
  EXPECT_LE(worst, halfLeaf);
  const double remaining = s.hm.remainingVolumeMm3();
  EXPECT_NEAR(enclosedVolume(smooth), remaining, 0.005 * remaining);
}

TEST(SmoothSurface, NoSelfIntersectionsBruteForce) {
  // Small cases, every triangle pair: what a slicer rejects.
  {
    tc::ErosionParams params;
    params.dMax = 4;
    tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
    const tc::Capsule cap{{0.3, -0.2, 0.1}, {0.3, -0.2, 0.1}, 2.0};
    hm.erode(cap);
    const tc::SurfaceMesh smooth = tc::smoothSurface(hm, {&cap, 1});
    EXPECT_TRUE(closedManifoldOriented(smooth));
    EXPECT_EQ(selfIntersections(smooth, nonManifoldVertices(hm.visibleSurface())), 0u);
  }
  {
    const Stroke s = stroke(4);
    const tc::SurfaceMesh smooth = tc::smoothSurface(s.hm, s.caps);
    EXPECT_TRUE(closedManifoldOriented(smooth));
    EXPECT_EQ(selfIntersections(smooth, nonManifoldVertices(s.hm.visibleSurface())), 0u);
  }
}

TEST(SmoothSurface, OracleFindsAPlantedIntersectionAndHole) {
  // The checks above must be able to fail: two crossing triangles, and an open mesh.
  tc::SurfaceMesh s;
  s.points = {0, 0, 0, 2, 0, 0, 0, 2, 0, 0.5, 0.5, -1, 0.5, 0.5, 1, 3, 3, 1};
  s.triangles = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_EQ(selfIntersections(s), 1u);
  EXPECT_FALSE(closedManifoldOriented(s));
}

// The guard of SmoothProjector::move (what renderers cache by): a capsule added later whose
// signed distance at the exact vertex exceeds the guard leaves the result bit for bit as a
// projector built from scratch with all capsules gives it. Vertices of a real cut, random
// strokes; the check must be able to fail: some vertices within their guard do change.
TEST(SmoothSurface, GuardBoundsWhatALaterCapsuleChanges) {
  tc::ErosionParams params;
  params.dMax = 5;
  tc::HierarchicalMesh hm(tc::makeCube12(10.0), params);
  std::vector<tc::Capsule> caps;
  for (int i = 0; i < 10; ++i) {
    const double x = -6.0 + 1.1 * i;
    caps.push_back({{x, 0.2 * i - 1.0, 4.6}, {x + 1.1, 0.2 * i - 0.8, 4.3 - 0.1 * i}, 1.2});
    hm.erode(caps.back());
  }
  const tc::SurfaceMesh exact = hm.visibleSurface();
  std::vector<std::uint32_t> rootOf(exact.points.size() / 3, tc::kNoTet);
  for (std::size_t t = 0; t < exact.triangles.size(); ++t) {
    for (const std::uint32_t v : exact.triangles[t]) rootOf[v] = exact.rootId[t];
  }
  // Later capsules: the stroke going on, one far away, one crossing the cut.
  const std::vector<tc::Capsule> later = {{{5.0, 1.0, 3.3}, {5.8, 1.2, 3.2}, 1.2},
                                          {{-4.0, -4.0, -4.0}, {-4.0, -4.0, -4.0}, 1.0},
                                          {{0.0, -2.0, 4.4}, {0.5, 2.0, 4.4}, 0.8}};
  std::size_t kept = 0, dropped = 0, changedWithin = 0;
  for (std::size_t n = 0; n < later.size(); ++n) {
    std::vector<tc::Capsule> all(caps.begin(), caps.begin() + static_cast<std::ptrdiff_t>(10));
    for (std::size_t k = 0; k <= n; ++k) all.push_back(later[k]);
    const std::vector<tc::Capsule> prev(all.begin(), all.end() - 1);
    const tc::SmoothProjector old(hm, prev);
    const tc::SmoothProjector fresh(hm, all);
    ASSERT_EQ(old.band(), fresh.band());
    for (std::size_t v = 0; v < rootOf.size(); ++v) {
      if (rootOf[v] == tc::kNoTet) continue;
      const tc::Vec3 p = pt(exact, static_cast<std::uint32_t>(v));
      const tc::SurfaceConstraint c = old.constraintOf(rootOf[v], old.snapBary(rootOf[v], p));
      tc::Vec3 a = p, b = p;
      double guard = 0.0;
      old.move(a, c, false, &guard);
      fresh.move(b, c, false);
      if (tc::SmoothProjector::capsuleDistance(p, all.back()) > guard) {
        ++kept;
        ASSERT_EQ(a, b) << "vertex " << v << " capsule " << n << " guard " << guard;
      } else {
        ++dropped;
        changedWithin += a != b;
      }
    }
  }
  std::printf("guard: %zu results kept, %zu dropped (%zu of them changed)\n", kept, dropped,
              changedWithin);
  EXPECT_GT(changedWithin, 0u);
  EXPECT_GT(kept, 10 * dropped);  // the guard is tight: most of the cut keeps its result
}

TEST(SmoothSurface, NoCapsulesNoChange) {
  tc::HierarchicalMesh hm(tc::makeCube12(10.0));
  const tc::Capsule cap{{5.0, 5.0, 5.0}, {5.0, 5.0, 5.0}, 2.0};
  hm.erode(cap);
  const tc::SurfaceMesh exact = hm.visibleSurface();
  const tc::SurfaceMesh same = tc::smoothSurface(hm, exact, {});
  EXPECT_EQ(same.points, exact.points);  // hanging vertices resolved, nothing moved
  EXPECT_GE(same.triangles.size(), exact.triangles.size());
  EXPECT_TRUE(closedManifoldOriented(same));
}

}  // namespace
