// SPDX-License-Identifier: AGPL-3.0-or-later
// Two shortcuts of the smooth cut's shading (issue 16's update cost, session 14), each against
// the path it replaces, bit for bit. Label `render`.
// - The rim note with memos (SurfaceShading::shadeCorners): the call to noteRimCorners is made
//   only for a root with a simplex on the original surface and a corner whose memo has not seen
//   the current rim set. The rim set and the order of the new rim points (takeNewRim) must be
//   those of the shading without memos (noteRimCorners per triangle, every corner looked up),
//   after every batch of capsules, and so must the normals.
// - orientShown with the winding inlined: it swaps corners 1 and 2 exactly when the rule written
//   out here (the sign of the float positions' winding, in double, against the sum of the
//   corner normals) is negative, for random, degenerate (zero) and tiny triangles, and
//   windsAgainstNormals gives the same rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "../core/oracle_geometry.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/surface_shading.h"

namespace tetdrill {
namespace {

struct Collect final : core::VisibleTriangleSink {
  std::vector<core::VisibleTriangle> tris;
  void add(const core::VisibleTriangle& t) override { tris.push_back(t); }
};

bool samePoints(const std::vector<render::SurfaceShading::RimPoint>& a,
                const std::vector<render::SurfaceShading::RimPoint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit for bit is the point
    if (std::memcmp(&a[i].x, &b[i].x, sizeof a[i].x) != 0 || a[i].root != b[i].root ||
        a[i].simplex != b[i].simplex) {
      return false;
    }
  }
  return true;
}

TEST(Smooth14Shortcuts, RimNoteWithMemosEqualsPlainPath) {
  std::size_t rimPoints = 0, cutTriangles = 0;
  for (const std::uint32_t seed : {3u, 29u, 977u}) {
    core::ErosionParams params;
    params.dMax = 4;
    core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(3, 3, 2, 4.0, {0, 0, 0}, 0.2, seed),
                                params);
    // Capsules about the top face (z = 8): the cuts reach the original surface (rim corners).
    const std::vector<core::Capsule> path =
        oracle::randomCapsules(16, {0, 0, 6}, {12, 12, 9}, 0.5, 0.4, 1.8, 2.5, seed);
    render::SurfaceShading plain, memoed;
    plain.setRoots(mesh);
    memoed.setRoots(mesh);
    std::vector<std::map<core::Vec3, render::SurfaceShading::CornerMemo>> memos(
        mesh.rootMesh().numTets());
    std::vector<render::SurfaceShading::RimPoint> a, b;
    for (std::size_t i = 0; i < path.size(); ++i) {
      mesh.erode(path[i]);
      plain.addCapsule(path[i]);
      memoed.addCapsule(path[i]);
      if (i % 3 != 2 && i + 1 != path.size()) continue;  // memos kept across batches
      for (std::uint32_t r = 0; r < mesh.rootMesh().numTets(); ++r) {
        Collect c;
        mesh.forEachVisibleTriangle(r, core::kAllRenderCells, c);
        for (const core::VisibleTriangle& t : c.tris) {
          float n0[9], n1[9];
          plain.beginRoot(r);
          plain.cornerNormals(t, n0);
          render::SurfaceShading::CornerMemo* m[3];
          for (int k = 0; k < 3; ++k) {
            auto [it, added] = memos[r].try_emplace(t.corners[k]);
            if (added) it->second.simplex = render::SurfaceShading::cornerSimplex(t, k);
            m[k] = &it->second;
          }
          memoed.beginRoot(r);
          memoed.cornerNormals(t, n1, m);
          if (!t.onBoundary) ++cutTriangles;
          // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit for bit is the point
          ASSERT_EQ(std::memcmp(n0, n1, sizeof n0), 0) << "seed " << seed << " root " << r;
        }
      }
      plain.takeNewRim(a);
      memoed.takeNewRim(b);
      EXPECT_TRUE(samePoints(a, b))
          << "seed " << seed << " after " << i + 1 << " capsules: " << a.size() << " against "
          << b.size() << " rim points";
      rimPoints += a.size();
    }
  }
  EXPECT_GT(cutTriangles, 1000u);
  EXPECT_GT(rimPoints, 50u);  // the rim is exercised
}

// The rule orientShown had, written out (before the winding was inlined into it).
bool windsAgainstRule(const float p[9], const float n[9]) {
  const double u[3] = {static_cast<double>(p[3]) - p[0], static_cast<double>(p[4]) - p[1],
                       static_cast<double>(p[5]) - p[2]};
  const double v[3] = {static_cast<double>(p[6]) - p[0], static_cast<double>(p[7]) - p[1],
                       static_cast<double>(p[8]) - p[2]};
  const double g[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  double s = 0.0;
  for (int d = 0; d < 3; ++d) s += g[d] * (static_cast<double>(n[d]) + n[3 + d] + n[6 + d]);
  return s < 0.0;
}

TEST(Smooth14Shortcuts, OrientShownEqualsWrittenOutRule) {
  core::ErosionParams params;
  params.dMax = 2;
  core::HierarchicalMesh mesh(oracle::makeJitteredKuhnMesh(1, 1, 1, 4.0, {0, 0, 0}, 0.1, 5u),
                              params);
  render::SurfaceShading shading;
  shading.setRoots(mesh);  // smooth cuts on, folds oriented (the defaults)
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> coord(-50.0f, 50.0f), unit(-1.0f, 1.0f);
  std::size_t swapped = 0, zero = 0;
  for (int i = 0; i < 60000; ++i) {
    float p[9], n[9];
    for (float& x : n) x = unit(rng);
    const int kind = i % 4;
    for (int k = 0; k < 9; ++k) p[k] = coord(rng);
    if (kind == 1) {
      // Degenerate: corner 2 on the line through 0 and 1, or a repeated corner (winding 0).
      for (int d = 0; d < 3; ++d) p[6 + d] = (i % 8 == 1) ? p[d] : p[3 + d];
    } else if (kind == 2) {
      // Tiny: corners a few float steps apart (the rounding of the differences matters).
      for (int d = 0; d < 3; ++d) {
        p[3 + d] = std::nextafter(p[d], p[d] + 1.0f);
        p[6 + d] = std::nextafter(std::nextafter(p[d], p[d] - 1.0f), p[d] - 1.0f);
      }
    } else if (kind == 3) {
      for (float& x : n) x = 0.0f;  // normals summing to zero
      n[i % 9] = (i % 16 == 3) ? -0.0f : 0.0f;
    }
    const bool want = windsAgainstRule(p, n);
    zero += (kind == 1 || kind == 3) ? 1 : 0;
    EXPECT_EQ(render::SurfaceShading::windsAgainstNormals(p, n), want) << "case " << i;
    float q[9], m[9];
    std::memcpy(q, p, sizeof q);
    std::memcpy(m, n, sizeof m);
    ASSERT_EQ(shading.orientShown(q, m), want) << "case " << i;
    if (want) {
      ++swapped;
      for (int d = 0; d < 3; ++d) {
        std::swap(p[3 + d], p[6 + d]);
        std::swap(n[3 + d], n[6 + d]);
      }
    }
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): bit for bit is the point
    ASSERT_TRUE(std::memcmp(p, q, sizeof p) == 0 && std::memcmp(n, m, sizeof n) == 0)
        << "case " << i;
  }
  EXPECT_GT(swapped, 5000u);
  EXPECT_GT(zero, 20000u);
  // Off: never swapped.
  shading.setOrientFolds(false);
  float p[9] = {0, 0, 0, 0, 1, 0, 1, 0, 0}, n[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  ASSERT_TRUE(windsAgainstRule(p, n));
  EXPECT_FALSE(shading.orientShown(p, n));
}

}  // namespace
}  // namespace tetdrill
