// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {
namespace {

using Tet = std::array<Vec3, 4>;

Vec3 mid(const Vec3& a, const Vec3& b) {
  return {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
}

Tet child(const Tet& p, int c) {
  Tet out;
  for (int k = 0; k < 4; ++k) {
    const auto vp = scheme::kChildVertices[c][k];
    out[k] = mid(p[vp.a], p[vp.b]);
  }
  return out;
}

double vol(const Tet& t) { return signedVolume(t[0], t[1], t[2], t[3]); }

// Barycentric coordinates of x in t (by volume ratios).
std::array<double, 4> bary(const Tet& t, const Vec3& x) {
  const double v = vol(t);
  std::array<double, 4> b{};
  for (int k = 0; k < 4; ++k) {
    Tet s = t;
    s[k] = x;
    b[k] = vol(s) / v;
  }
  return b;
}

const Tet kIrregular = {{{0.1, -0.2, 0.05}, {2.3, 0.1, -0.3}, {0.4, 1.7, 0.2}, {0.6, 0.3, 1.9}}};

TEST(Subdivision, ChildrenHaveAnEighthOfTheVolumeAndTheTabledSign) {
  const double pv = vol(kIrregular);
  double sum = 0;
  for (int c = 0; c < 8; ++c) {
    const double cv = vol(child(kIrregular, c));
    EXPECT_NEAR(std::abs(cv), pv / 8, 1e-12 * pv) << c;
    EXPECT_EQ(cv > 0 ? 1 : -1, scheme::tables().childSign[c]) << c;
    sum += std::abs(cv);
  }
  EXPECT_NEAR(sum, pv, 1e-12 * pv);
}

TEST(Subdivision, ChildrenTileTheParent) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    // Random point in the parent (uniform barycentric via sorted uniforms).
    double s[3] = {u(rng), u(rng), u(rng)};
    std::sort(s, s + 3);
    const double w[4] = {s[0], s[1] - s[0], s[2] - s[1], 1 - s[2]};
    Vec3 x{};
    for (int k = 0; k < 4; ++k) {
      for (int j = 0; j < 3; ++j) x[j] += w[k] * kIrregular[k][j];
    }
    int inside = 0;
    for (int c = 0; c < 8; ++c) {
      const auto b = bary(child(kIrregular, c), x);
      if (*std::min_element(b.begin(), b.end()) > 1e-12) ++inside;
    }
    EXPECT_EQ(inside, 1) << i;
  }
}

TEST(Subdivision, FaceTables) {
  const auto& t = scheme::tables();
  for (int c = 0; c < 8; ++c) {
    std::set<int> labels;
    int onParent = 0;
    for (int f = 0; f < 4; ++f) {
      const auto& cf = t.childFace[c][f];
      if (cf.parentFace >= 0) {
        ++onParent;
        EXPECT_TRUE(labels.insert(cf.parentFace).second) << "two faces on one parent face";
        // Geometric check: the face's points have zero weight for the parent vertex parentFace.
        for (int k = 0; k < 4; ++k) {
          if (k == f) continue;
          const auto vp = scheme::kChildVertices[c][k];
          EXPECT_NE(vp.a, cf.parentFace);
          EXPECT_NE(vp.b, cf.parentFace);
        }
        const auto back = t.childOnFace[cf.parentFace][cf.sub];
        EXPECT_EQ(back.child, c);
        EXPECT_EQ(back.face, f);
        // The paper's face-index property holds for the corner children in Bey's order.
        if (c < 4) {
          EXPECT_EQ(cf.parentFace, f) << "corner child " << c;
        }
      } else {
        const auto& sib = t.childFace[cf.sibling][cf.siblingMap[f]];
        EXPECT_LT(sib.parentFace, 0);
        EXPECT_EQ(sib.sibling, c);
        for (int k = 0; k < 4; ++k) {
          if (k == f) continue;
          EXPECT_EQ(scheme::kChildVertices[c][k],
                    scheme::kChildVertices[cf.sibling][cf.siblingMap[k]]);
        }
      }
    }
    EXPECT_EQ(onParent, c < 4 ? 3 : 1) << c;
  }
  // Every parent face is covered by 4 children (3 corners + centre).
  for (int g = 0; g < 4; ++g) {
    std::set<int> kids;
    for (int s = 0; s < 5; ++s) {
      if (s != g) kids.insert(t.childOnFace[g][s].child);
    }
    EXPECT_EQ(kids.size(), 4u);
  }
}

// Normalised sorted edge lengths: a similarity invariant.
std::array<double, 6> shape(const Tet& t) {
  std::array<double, 6> e{};
  int n = 0;
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      e[n++] = std::hypot(t[a][0] - t[b][0], t[a][1] - t[b][1], t[a][2] - t[b][2]);
    }
  }
  std::sort(e.begin(), e.end());
  for (double& x : e) x /= e[5];
  return e;
}

void collect(const Tet& t, int depth, std::vector<std::array<double, 6>>& classes) {
  const auto s = shape(t);
  bool found = false;
  for (const auto& c : classes) {
    double d = 0;
    for (int k = 0; k < 6; ++k) d = std::max(d, std::abs(c[k] - s[k]));
    if (d < 1e-9) found = true;
  }
  if (!found) classes.push_back(s);
  if (depth == 0) return;
  for (int c = 0; c < 8; ++c) collect(child(t, c), depth - 1, classes);
}

TEST(Subdivision, AtMostThreeSimilarityClassesToDepth6) {
  std::vector<std::array<double, 6>> descendants;
  for (int c = 0; c < 8; ++c) collect(child(kIrregular, c), 5, descendants);
  EXPECT_LE(descendants.size(), 3u);
  EXPECT_GE(descendants.size(), 1u);
}

TEST(Subdivision, LatticeMatchesGeometry) {
  auto lat = scheme::rootLattice();
  Tet geo = kIrregular;
  const int path[] = {4, 7, 0, 5, 6, 3};
  for (int c : path) {
    lat = scheme::childLattice(lat, c);
    geo = child(geo, c);
  }
  for (int k = 0; k < 4; ++k) {
    std::uint64_t sum = 0;
    Vec3 x{};
    for (int j = 0; j < 4; ++j) {
      sum += lat[k][j];
      for (int d = 0; d < 3; ++d)
        x[d] += lat[k][j] / double(scheme::kLatticeOne) * kIrregular[j][d];
    }
    EXPECT_EQ(sum, scheme::kLatticeOne);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(x[d], geo[k][d], 1e-12);
  }
}

TEST(Subdivision, NodeIndexArithmetic) {
  EXPECT_EQ(scheme::childIndex(0, 0), 1u);
  EXPECT_EQ(scheme::childIndex(0, 7), 8u);
  EXPECT_EQ(scheme::parentIndex(8), 0u);
  EXPECT_EQ(scheme::parentIndex(9), 1u);
  EXPECT_EQ(scheme::depthOf(0), 0);
  EXPECT_EQ(scheme::depthOf(8), 1);
  EXPECT_EQ(scheme::depthOf(9), 2);
  std::uint64_t i = 0;
  for (int d = 0; d < scheme::kMaxDepth; ++d) i = scheme::childIndex(i, 7);
  EXPECT_EQ(scheme::depthOf(i), scheme::kMaxDepth);
  EXPECT_EQ(scheme::childNumber(i), 7);
}

}  // namespace
}  // namespace tetdrill::core
