// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::core {
namespace {

// Signed volume enclosed by a triangle surface (divergence theorem).
double enclosedVolume(const SurfaceMesh& s) {
  double v = 0;
  for (const auto& t : s.triangles) {
    const Vec3 a = {s.points[3 * t[0]], s.points[3 * t[0] + 1], s.points[3 * t[0] + 2]};
    const Vec3 b = {s.points[3 * t[1]], s.points[3 * t[1] + 1], s.points[3 * t[1] + 2]};
    const Vec3 c = {s.points[3 * t[2]], s.points[3 * t[2] + 1], s.points[3 * t[2] + 2]};
    v += signedVolume({0, 0, 0}, a, b, c);
  }
  return v;
}

// Closed and consistently oriented: the oriented area vectors sum to zero, so the enclosed volume
// does not depend on the origin. (Faces of neighbouring leaves of different depths meet in
// T-junctions, so edges are not matched one to one; the oracle tests check ray parity.)
void expectClosed(const SurfaceMesh& s) {
  double n[3] = {0, 0, 0};
  double area = 0;
  for (const auto& t : s.triangles) {
    double p[3][3];
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) p[k][d] = s.points[3 * t[k] + d];
    }
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    const double a = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    EXPECT_GT(a, 0.0);
    area += a;
    for (int d = 0; d < 3; ++d) n[d] += c[d];
  }
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(n[d], 0.0, 1e-12 * std::max(area, 1.0));
}

double subTetVolume(const SubTetMesh& m) {
  double v = 0;
  for (const auto& t : m.tets) {
    auto p = [&](std::uint32_t i) {
      return Vec3{m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]};
    };
    const double tv = signedVolume(p(t[0]), p(t[1]), p(t[2]), p(t[3]));
    EXPECT_GT(tv, 0);
    v += tv;
  }
  return v;
}

void expectConsistent(const HierarchicalMesh& h) {
  const double rem = h.remainingVolumeMm3();
  const SurfaceMesh s = h.visibleSurface();
  const SubTetMesh m = h.remainingSubTets();
  EXPECT_NEAR(subTetVolume(m), rem, 1e-9 * h.initialVolumeMm3());
  EXPECT_NEAR(enclosedVolume(s), rem, 1e-9 * h.initialVolumeMm3());
  expectClosed(s);
  const HierarchyStats st = h.stats();
  EXPECT_EQ(st.liveLeaves, m.tets.size());
  EXPECT_LE(st.leaves, st.nodes);
  EXPECT_GE(st.visibleFaces > 0, !s.triangles.empty());
  EXPECT_EQ(s.rootId.size(), s.triangles.size());
  // Per-root surfaces (incremental rendering) add up to the whole one.
  std::size_t perRoot = 0;
  for (std::uint32_t r = 0; r < h.rootMesh().numTets(); ++r) {
    SurfaceMesh one;
    h.appendVisibleTriangles(r, one);
    perRoot += one.triangles.size();
    EXPECT_EQ(h.isBorderRoot(r), !one.triangles.empty()) << r;
    for (std::uint32_t id : one.rootId) EXPECT_EQ(id, r);
  }
  EXPECT_EQ(perRoot, s.triangles.size());
  // Every face with its visible bit set shows at least one triangle.
  EXPECT_LE(st.visibleFaces, s.triangles.size());
}

TEST(Hierarchy, FreshCube12) {
  HierarchicalMesh h(makeCube12(), {});
  EXPECT_NEAR(h.initialVolumeMm3(), 1000.0, 1e-9);
  EXPECT_NEAR(h.remainingVolumeMm3(), 1000.0, 1e-9);
  const auto st = h.stats();
  EXPECT_EQ(st.nodes, 12u);
  EXPECT_EQ(st.leaves, 12u);
  EXPECT_EQ(st.visibleFaces, 12u);
  const auto s = h.visibleSurface();
  EXPECT_EQ(s.triangles.size(), 12u);
  EXPECT_EQ(s.points.size(), 8u * 3);
  expectConsistent(h);
}

TEST(Hierarchy, SphereInsideCube12) {
  ErosionParams p;
  p.dMax = 4;
  HierarchicalMesh h(makeCube12(), p);
  const StepResult r = h.erode({{1.0, 0.5, -0.7}, {1.0, 0.5, -0.7}, 2.5});
  EXPECT_GT(r.removedVolumeMm3, 0.0);
  EXPECT_GT(r.erasedNodes, 0u);
  EXPECT_GT(r.refinedNodes, 0u);
  EXPECT_NEAR(h.remainingVolumeMm3() + r.removedVolumeMm3, 1000.0, 1e-9);
  EXPECT_TRUE(h.verifyTreeTable());
  // The ball (65.4 mm^3) is approximated within a few percent at depth 4.
  const double exact = 4.0 / 3.0 * M_PI * 2.5 * 2.5 * 2.5;
  EXPECT_NEAR(r.removedVolumeMm3, exact, 0.15 * exact);
  EXPECT_TRUE(std::is_sorted(r.changedRoots.begin(), r.changedRoots.end()));
  EXPECT_FALSE(r.changedRoots.empty());
  expectConsistent(h);
  // A cavity inside the cube: the surface has the 12 outer faces (subdivided) + the cavity.
  const auto st = h.stats();
  EXPECT_GT(st.nodes, 12u);
  EXPECT_GT(st.bytesPerNode, 0.0);
}

TEST(Hierarchy, RandomStrokesStayConsistent) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  std::uniform_real_distribution<double> ur(0.5, 2.0);
  ErosionParams p;
  p.dMax = 4;
  HierarchicalMesh h(makeCube12(), p);
  double removed = 0;
  for (int i = 0; i < 12; ++i) {
    const Capsule c{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, ur(rng)};
    removed += h.erode(c).removedVolumeMm3;
    EXPECT_NEAR(h.remainingVolumeMm3() + removed, 1000.0, 1e-9);
  }
  expectConsistent(h);
}

TEST(Hierarchy, ErodingEverythingLeavesNothing) {
  ErosionParams p;
  p.dMax = 3;
  HierarchicalMesh h(makeCube12(), p);
  h.erode({{-1, 0, 0}, {1, 0, 0}, 2.0});  // a cavity first, so that hierarchies exist
  h.erode({{0, 0, 0}, {0, 0, 0}, 20.0});
  EXPECT_EQ(h.remainingVolumeMm3(), 0.0);
  EXPECT_TRUE(h.visibleSurface().triangles.empty());
  EXPECT_TRUE(h.remainingSubTets().tets.empty());
  EXPECT_EQ(h.stats().liveLeaves, 0u);
  for (std::uint32_t r = 0; r < 12; ++r) EXPECT_FALSE(h.isBorderRoot(r));
}

TEST(Hierarchy, RejectsBadParams) {
  ErosionParams p;
  p.dMax = 21;
  EXPECT_THROW(HierarchicalMesh(makeCube12(), p), InputError);
  p.dMax = -1;
  EXPECT_THROW(HierarchicalMesh(makeCube12(), p), InputError);
  p = {};
  p.aMin = std::nan("");
  EXPECT_THROW(HierarchicalMesh(makeCube12(), p), InputError);
}

TEST(Hierarchy, CopyIsAnIndependentSnapshot) {
  ErosionParams p;
  p.dMax = 3;
  HierarchicalMesh h(makeCube12(), p);
  HierarchicalMesh copy = h;
  h.erode({{5, 5, 5}, {5, 5, 5}, 3.0});
  EXPECT_LT(h.remainingVolumeMm3(), 1000.0);
  EXPECT_NEAR(copy.remainingVolumeMm3(), 1000.0, 1e-9);
}

// Cuts cube12 with a wall of strokes at x = 2 (radius 1): two fragments.
void cutWall(HierarchicalMesh& h) {
  for (double z = -6.0; z <= 6.0; z += 0.5) h.erode({{2.0, -6.0, z}, {2.0, 6.0, z}, 1.0});
}

TEST(Hierarchy, FragmentsAfterACut) {
  ErosionParams p;
  p.dMax = 4;
  HierarchicalMesh h(makeCube12(), p);
  EXPECT_EQ(h.fragments().volumesMm3.size(), 1u);
  h.erode({{0, 0, 0}, {0, 0, 0}, 1.0});
  ASSERT_EQ(h.fragments().volumesMm3.size(), 1u);  // a cavity does not split the cube
  cutWall(h);
  const FragmentReport rep = h.fragments();
  // Two big pieces, and possibly loose single sub-tets left in the wall (centroid outside).
  ASSERT_GE(rep.volumesMm3.size(), 2u);
  double sum = 0;
  for (double v : rep.volumesMm3) sum += v;
  EXPECT_NEAR(sum, h.remainingVolumeMm3(), 1e-9);
  for (std::size_t i = 2; i < rep.volumesMm3.size(); ++i) EXPECT_LT(rep.volumesMm3[i], 1.0);
  StepResult chips;
  ASSERT_EQ(h.fragments(1.0, &chips).volumesMm3.size(), 2u);
  EXPECT_NEAR(chips.removedVolumeMm3, sum - rep.volumesMm3[0] - rep.volumesMm3[1], 1e-9);
  EXPECT_GT(rep.volumesMm3[0], rep.volumesMm3[1]);
  // The small piece (x > 3) is about 2 x 10 x 10 mm.
  EXPECT_NEAR(rep.volumesMm3[1], 200.0, 40.0);
  const double before = h.remainingVolumeMm3();
  StepResult removed;
  const FragmentReport kept = h.fragments(rep.volumesMm3[1] + 1.0, &removed);
  ASSERT_EQ(kept.volumesMm3.size(), 1u);
  EXPECT_NEAR(removed.removedVolumeMm3, rep.volumesMm3[1], 1e-9);
  EXPECT_NEAR(h.remainingVolumeMm3(), before - rep.volumesMm3[1], 1e-9);
  EXPECT_FALSE(removed.changedRoots.empty());
  EXPECT_EQ(h.fragments().volumesMm3.size(), 1u);
  expectConsistent(h);
}

TEST(Hierarchy, SaveLoadRoundTrip) {
  ErosionParams p;
  p.dMax = 4;
  p.aMin = 0.01;
  HierarchicalMesh h(makeCube12(), p);
  h.erode({{1, 2, 3}, {-2, 0, 4}, 1.7});
  h.erode({{4, 4, 4}, {4, 4, 4}, 2.0});
  std::stringstream ss;
  h.save(ss);
  const std::string bytes = ss.str();
  std::istringstream in(bytes);
  HierarchicalMesh g = HierarchicalMesh::load(in, "s.tds");
  EXPECT_EQ(g.params().dMax, 4);
  EXPECT_DOUBLE_EQ(g.params().aMin, 0.01);
  EXPECT_EQ(g.remainingVolumeMm3(), h.remainingVolumeMm3());
  EXPECT_EQ(g.stats().nodes, h.stats().nodes);
  EXPECT_EQ(g.stats().visibleFaces, h.stats().visibleFaces);
  const auto a = h.visibleSurface(), b = g.visibleSurface();
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(h.remainingSubTets().tets, g.remainingSubTets().tets);
  std::stringstream again;
  g.save(again);
  EXPECT_EQ(again.str(), bytes);
  // Both continue identically.
  const Capsule c{{-3, -3, -3}, {0, 1, 0}, 1.2};
  EXPECT_EQ(h.erode(c).removedVolumeMm3, g.erode(c).removedVolumeMm3);
  EXPECT_EQ(h.remainingSubTets().tets, g.remainingSubTets().tets);

  // Corrupt streams are rejected with the name.
  auto expectCorrupt = [](const std::string& data) {
    std::istringstream bad(data);
    try {
      HierarchicalMesh::load(bad, "s.tds");
      ADD_FAILURE() << "accepted a corrupt session";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("s.tds"), std::string::npos);
    }
  };
  expectCorrupt("");
  expectCorrupt("not a session at all");
  expectCorrupt(bytes.substr(0, bytes.size() / 2));
  expectCorrupt(bytes.substr(0, bytes.size() - 3));
  std::string garbage = bytes;
  for (std::size_t i = bytes.size() - 200; i < bytes.size(); ++i)
    garbage[i] = static_cast<char>(0xff);
  expectCorrupt(garbage);
}

TEST(Hierarchy, BudgetLimitsErasure) {
  ErosionParams p;
  p.dMax = 4;
  const Capsule c{{0, 0, 0}, {2, 0, 0}, 2.0};
  HierarchicalMesh free(makeCube12(), p);
  const double all = free.erode(c).removedVolumeMm3;

  HierarchicalMesh none(makeCube12(), p);
  ErosionBudget zero;
  zero.energyJ = 0.0;
  const StepResult r0 = none.erode(c, zero);
  EXPECT_EQ(r0.removedVolumeMm3, 0.0);
  EXPECT_GT(r0.refinedNodes, 0u);

  // Density 1000 HU: 0.05 J/mm^3, so 1 J removes at most 20 mm^3.
  HierarchicalMesh some(makeCube12(), p);
  ErosionBudget b;
  b.energyJ = 1.0;
  const StepResult r1 = some.erode(c, b);
  EXPECT_GT(r1.removedVolumeMm3, 0.0);
  EXPECT_LE(r1.removedVolumeMm3, 20.0 + 1e-9);
  EXPECT_NEAR(b.energyJ, 1.0 - r1.removedVolumeMm3 * 0.05, 1e-12);
  EXPECT_GE(b.energyJ, 0.0);
  // More work on the same spot finishes the job; the nearest material went first.
  b.energyJ += 1000.0;
  const StepResult r2 = some.erode(c, b);
  EXPECT_NEAR(r1.removedVolumeMm3 + r2.removedVolumeMm3, all, 1e-9);
  EXPECT_NEAR(some.remainingVolumeMm3(), free.remainingVolumeMm3(), 1e-9);
  expectConsistent(some);
}

// n^3 cubes of side h, each split into 6 tets around its main diagonal (a conforming mesh).
TetMesh gridMesh(int n, double h) {
  TetMesh m;
  auto id = [&](int x, int y, int z) {
    return static_cast<std::uint32_t>((z * (n + 1) + y) * (n + 1) + x);
  };
  for (int z = 0; z <= n; ++z) {
    for (int y = 0; y <= n; ++y) {
      for (int x = 0; x <= n; ++x) m.points.insert(m.points.end(), {x * h, y * h, z * h});
    }
  }
  const int paths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        for (const auto& pa : paths) {
          int c[3] = {x, y, z};
          std::array<std::uint32_t, 4> t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int k = 0; k < 3; ++k) {
            ++c[pa[k]];
            t[k + 1] = id(c[0], c[1], c[2]);
          }
          m.tets.push_back(t);
        }
      }
    }
  }
  validateAndOrient(m);
  return m;
}

TEST(Hierarchy, GridCullingMatchesBruteForceAtDepth0) {
  const TetMesh mesh = gridMesh(8, 1.0);
  ErosionParams p;
  p.dMax = 0;
  HierarchicalMesh h(mesh, p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 9.0);
  std::vector<Capsule> caps;
  for (int i = 0; i < 10; ++i)
    caps.push_back({{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.9});
  for (const auto& c : caps) h.erode(c);
  auto inside = [&](const Capsule& c, const Vec3& q) {
    const Vec3 ab = {c.b[0] - c.a[0], c.b[1] - c.a[1], c.b[2] - c.a[2]};
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double t =
        l2 > 0 ? ((q[0] - c.a[0]) * ab[0] + (q[1] - c.a[1]) * ab[1] + (q[2] - c.a[2]) * ab[2]) / l2
               : 0;
    t = std::clamp(t, 0.0, 1.0);
    const double d[3] = {c.a[0] + t * ab[0] - q[0], c.a[1] + t * ab[1] - q[1],
                         c.a[2] + t * ab[2] - q[2]};
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= c.radius * c.radius;
  };
  std::vector<std::uint32_t> expected;
  for (std::uint32_t r = 0; r < mesh.numTets(); ++r) {
    Vec3 g{};
    for (int k = 0; k < 4; ++k) {
      for (int j = 0; j < 3; ++j) g[j] += 0.25 * mesh.point(mesh.tets[r][k])[j];
    }
    bool erased = false;
    for (const auto& c : caps) erased = erased || inside(c, g);
    if (!erased) expected.push_back(r);
  }
  EXPECT_LT(expected.size(), mesh.numTets());
  EXPECT_EQ(h.remainingSubTets().rootId, expected);
}

TEST(Hierarchy, MultiRootMeshStaysConsistent) {
  ErosionParams p;
  p.dMax = 3;
  HierarchicalMesh h(gridMesh(3, 2.0), p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 6.5);
  std::uniform_real_distribution<double> ur(0.4, 1.5);
  double removed = 0;
  for (int i = 0; i < 10; ++i) {
    const StepResult r = h.erode({{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, ur(rng)});
    removed += r.removedVolumeMm3;
  }
  EXPECT_NEAR(h.initialVolumeMm3(), 216.0, 1e-9);
  EXPECT_NEAR(h.remainingVolumeMm3() + removed, 216.0, 1e-9);
  EXPECT_GT(removed, 1.0);
  expectConsistent(h);
  EXPECT_TRUE(h.verifyTreeTable());
}

TEST(Hierarchy, ArbitraryVertexOrderAcrossRootFaces) {
  // Shuffle each root's vertex order: neighbouring roots then see their shared face through
  // every kind of vertex permutation, and the sub-face mapping across roots must still match.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    TetMesh m = makeCube12();
    for (auto& t : m.tets) std::shuffle(t.begin(), t.end(), rng);
    validateAndOrient(m);
    ErosionParams p;
    p.dMax = 3;
    HierarchicalMesh h(m, p);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (int i = 0; i < 5; ++i) h.erode({{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 1.3});
    EXPECT_LT(h.remainingVolumeMm3(), 1000.0);
    expectConsistent(h);
    EXPECT_TRUE(h.verifyTreeTable());
  }
}

TEST(Hierarchy, DeepestLevel) {
  // dMax 20: 64-bit node indices and the 2^20 lattice at their limit.
  ErosionParams p;
  p.dMax = 20;
  HierarchicalMesh h(makeCube12(), p);
  const double r = 2e-5;
  const StepResult s = h.erode({{1.2345, -0.5, 5.0 - 1e-5}, {1.2345, -0.5, 5.0 - 1e-5}, r});
  EXPECT_GT(s.removedVolumeMm3, 0.0);
  EXPECT_LT(s.removedVolumeMm3, 4.0 / 3.0 * M_PI * r * r * r);  // half a ball, cut by the cube
  std::uint8_t deepest = 0;
  for (std::uint8_t d : h.remainingSubTets().depth) deepest = std::max(deepest, d);
  EXPECT_EQ(deepest, 20);
  const SurfaceMesh surf = h.visibleSurface();
  expectClosed(surf);
  EXPECT_GT(surf.triangles.size(), 12u);
  EXPECT_TRUE(h.verifyTreeTable());
  EXPECT_LT(h.stats().nodes, 200000u);
}

}  // namespace
}  // namespace tetdrill::core
