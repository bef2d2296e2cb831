// SPDX-License-Identifier: AGPL-3.0-or-later
// Issue 10, session 16: a child's same-level neighbours (core/src/neighbours.h). The erosion walk
// fills a child's 4 refs with childRefsInto, one switch on the child and each face's case known
// at compile time (childParentFace), instead of childRefInto per face, which branches on whether
// the face lies inside the parent. Both must give the same refs, field by field, for every child
// and every kind of parent ref (a neighbour root with any vertex map, the mesh boundary), and the
// compile-time table must be the scheme's.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>

#include "neighbours.h"
#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

TEST(ChildRefs16, CompileTimeParentFacesAreTheScheme) {
  const auto& tables = core::scheme::tables();
  int inside = 0;
  for (int c = 0; c < 8; ++c) {
    for (int f = 0; f < 4; ++f) {
      EXPECT_EQ(hc::childParentFace(c, f), tables.childFace[c][f].parentFace)
          << "child " << c << " face " << f;
      inside += hc::childParentFace(c, f) < 0;
    }
  }
  // Red refinement: a corner child has 1 face inside the parent (on the octahedron), an inner
  // child 3 (1 on the octahedron, 2 shared with the other inner children).
  EXPECT_EQ(inside, 4 * 1 + 4 * 3);
}

TEST(ChildRefs16, AllFourRefsEqualTheRefOfEachFace) {
  std::mt19937 rng(16);
  std::uniform_int_distribution<std::uint32_t> root(0, 5000);
  std::uniform_int_distribution<int> slot(0, 3);
  std::uniform_int_distribution<std::uint64_t> index(0, 4680);
  int boundaries = 0, crossings = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::array<hc::NbRef, 4> parent{};
    for (int g = 0; g < 4; ++g) {
      if (slot(rng) == 0) continue;  // a boundary ref (NbRef{})
      parent[g].root = root(rng);
      parent[g].face = static_cast<std::uint8_t>(slot(rng));
      for (auto& m : parent[g].vmap) m = static_cast<std::uint8_t>(slot(rng));
      parent[g].index = index(rng);
    }
    const std::uint32_t ours = root(rng);
    const std::uint64_t parentIdx = index(rng);
    for (int c = 0; c < 8; ++c) {
      std::array<hc::NbRef, 4> all{};
      hc::childRefsInto(all, parent, ours, parentIdx, c);
      for (int f = 0; f < 4; ++f) {
        const hc::NbRef one = hc::childRef(parent, ours, parentIdx, c, f);
        EXPECT_EQ(all[f].root, one.root) << c << " " << f;
        EXPECT_EQ(all[f].face, one.face) << c << " " << f;
        EXPECT_EQ(all[f].vmap, one.vmap) << c << " " << f;
        EXPECT_EQ(all[f].index, one.index) << c << " " << f;
        boundaries += one.root == core::kNoTet;
        crossings += one.root != core::kNoTet && one.root != ours;
        if (HasFailure()) return;
      }
    }
  }
  EXPECT_GT(boundaries, 1000);
  EXPECT_GT(crossings, 1000);
}

}  // namespace
}  // namespace tetdrill
