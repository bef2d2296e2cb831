// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::core {
namespace {

double vol(const TetMesh& m, std::size_t t) {
  const auto& v = m.tets[t];
  return signedVolume(m.point(v[0]), m.point(v[1]), m.point(v[2]), m.point(v[3]));
}

TEST(TetMesh, Cube12HasTwelvePositiveTetsAndVolume1000) {
  TetMesh m = makeCube12();
  EXPECT_EQ(m.numTets(), 12u);
  EXPECT_EQ(m.numPoints(), 9u);
  EXPECT_NEAR(totalVolume(m), 1000.0, 1e-9);
  for (std::size_t t = 0; t < m.numTets(); ++t) EXPECT_NEAR(vol(m, t), 1000.0 / 12, 1e-9);
  EXPECT_NO_THROW(validateAndOrient(m));
  const Adjacency adj = buildAdjacency(m);
  EXPECT_EQ(adj.boundary.size(), 12u);  // 6 cube faces x 2 triangles
}

TEST(TetMesh, SignedVolumeSign) {
  EXPECT_NEAR(signedVolume({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 1.0 / 6, 1e-15);
  EXPECT_NEAR(signedVolume({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}), -1.0 / 6, 1e-15);
}

TEST(TetMesh, ValidateFlipsNegativeTets) {
  TetMesh m = makeCube12(4.0);
  for (std::size_t t = 0; t < m.numTets(); t += 2) std::swap(m.tets[t][2], m.tets[t][3]);
  for (std::size_t t = 0; t < m.numTets(); t += 2) ASSERT_LT(vol(m, t), 0);
  validateAndOrient(m, "flipped");
  for (std::size_t t = 0; t < m.numTets(); ++t) EXPECT_GT(vol(m, t), 0);
  EXPECT_NEAR(totalVolume(m), 64.0, 1e-12);
}

void expectRejected(TetMesh m, const std::string& needle) {
  try {
    validateAndOrient(m, "bad.vtu");
    FAIL() << "accepted a mesh that should fail with '" << needle << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.vtu"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(TetMesh, RejectsBadInput) {
  TetMesh empty;
  expectRejected(empty, "no tetrahedra");

  TetMesh nan = makeCube12();
  nan.points[4] = std::numeric_limits<double>::quiet_NaN();
  expectRejected(nan, "non-finite");

  TetMesh inf = makeCube12();
  inf.points[0] = std::numeric_limits<double>::infinity();
  expectRejected(inf, "non-finite");

  TetMesh range = makeCube12();
  range.tets[3][1] = 9;
  expectRejected(range, "out of range");

  TetMesh repeated = makeCube12();
  repeated.tets[0][1] = repeated.tets[0][0];
  expectRejected(repeated, "degenerate");

  TetMesh flat;
  flat.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  flat.tets = {{0, 1, 2, 3}};
  expectRejected(flat, "degenerate");

  // Three tets on one face.
  TetMesh fan;
  fan.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 1, 1, 1};
  fan.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}};
  expectRejected(fan, "non-manifold");

  // Two tets on the same side of a shared face overlap.
  TetMesh overlap;
  overlap.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.1, 0.1, 2};
  overlap.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}};
  expectRejected(overlap, "overlap");

  TetMesh density = makeCube12();
  density.density.resize(5);
  expectRejected(density, "density");

  TetMesh material = makeCube12();
  material.material.resize(13);
  expectRejected(material, "material");

  TetMesh ragged = makeCube12();
  ragged.points.pop_back();
  expectRejected(ragged, "multiple of 3");
}

TEST(TetMesh, AdjacencyIsSymmetricWithConsistentPermutations) {
  TetMesh m = makeCube12();
  // Shuffle vertex order inside tets so that the permutations are not trivial.
  for (std::size_t t = 0; t < m.numTets(); ++t) {
    auto& v = m.tets[t];
    std::rotate(v.begin(), v.begin() + static_cast<long>(t % 4), v.end());
  }
  validateAndOrient(m);
  const Adjacency adj = buildAdjacency(m);
  ASSERT_EQ(adj.faces.size(), m.numTets());
  std::size_t boundary = 0;
  for (std::uint32_t t = 0; t < m.numTets(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const auto& e = adj.faces[t][f];
      if (e.tet == kNoTet) {
        ++boundary;
        continue;
      }
      const auto& back = adj.faces[e.tet][e.face];
      EXPECT_EQ(back.tet, t);
      EXPECT_EQ(back.face, f);
      for (int k = 0; k < 3; ++k) {
        const int ours = k < f ? k : k + 1;
        const int theirs = e.perm[k] < e.face ? e.perm[k] : e.perm[k] + 1;
        EXPECT_EQ(m.tets[t][ours], m.tets[e.tet][theirs]);
        EXPECT_EQ(back.perm[e.perm[k]], k);
      }
    }
  }
  EXPECT_EQ(boundary, adj.boundary.size());
  EXPECT_EQ(boundary, 12u);
}

}  // namespace
}  // namespace tetdrill::core
