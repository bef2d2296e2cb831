// SPDX-License-Identifier: AGPL-3.0-or-later
// The load-time check of the visible bits (core/src/visibility_check.cpp, used by
// HierarchicalMesh::load; issue 10): a session's visible bits must follow from its tree.
//  - every state the erosion makes passes it, after the steps of random hand paths (cube12, a
//    jittered Kuhn grid, an a_min case), and such a session saves and loads;
//  - a single flipped visible bit of a live leaf, or a kMayShow hint cleared above a visible
//    face, is found, and a saved session with such a flip is refused with a one-line error that
//    names the file.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "erosion.h"
#include "hand_path.h"
#include "hierarchy_state.h"
#include "live_leaves.h"
#include "oracle_path.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "visibility_check.h"

namespace tetdrill {
namespace {

namespace hc = core::hierarchy;

using test::makeState;

TEST(SessionVisibility, EveryErodedStatePassesAndFlipsAreFound) {
  for (const PathCase& c : commonPathCases()) {
    hc::HierarchyState h = makeState(c);
    ASSERT_TRUE(hc::visibleBitsConsistent(h)) << c.name << ": the fresh mesh";
    std::mt19937_64 rng(7 + static_cast<std::uint64_t>(c.params.dMax));
    std::uint64_t flipped = 0, hints = 0;
    const auto path = handPath(40, c.lo, c.hi, c.rMin, c.rMax, 313 + c.params.dMax);
    for (std::size_t i = 0; i < path.size(); ++i) {
      hc::erode(h, path[i]);
      if (i % 5 != 4) continue;
      std::string why;
      ASSERT_TRUE(hc::visibleBitsConsistent(h, &why)) << c.name << " step " << i << ": " << why;
      // The live leaves of the trees, and the internal nodes with the hint.
      const std::vector<test::Leaf> leaves = test::liveLeaves(h);
      std::vector<std::uint64_t> hinted;
      for (std::uint64_t s = 0; s < h.pool.size(); ++s) {
        if (hc::isInternal(h.pool[s]) && (h.pool[s] & hc::kMayShow)) hinted.push_back(s);
      }
      for (int k = 0; k < 20 && !leaves.empty(); ++k) {
        const test::Leaf& l = leaves[rng() % leaves.size()];
        const std::uint32_t bit = 1u << (rng() % 4);
        h.pool[l.slot] ^= bit;
        ASSERT_FALSE(hc::visibleBitsConsistent(h, &why))
            << c.name << " step " << i << ": a flipped bit of root " << l.root << " index "
            << l.index << " went unseen";
        EXPECT_NE(why.find(std::to_string(l.root)), std::string::npos) << why;
        h.pool[l.slot] ^= bit;
        ++flipped;
      }
      // A hint may be stale (set over a subtree that no longer shows), so not every clear is
      // wrong; one over a visible face must be found.
      for (int k = 0; k < 5 && !hinted.empty(); ++k) {
        const std::uint64_t s = hinted[rng() % hinted.size()];
        h.pool[s] &= ~hc::kMayShow;
        hints += hc::visibleBitsConsistent(h) ? 0u : 1u;
        h.pool[s] |= hc::kMayShow;
      }
      ASSERT_TRUE(hc::visibleBitsConsistent(h)) << c.name << ": restored";
    }
    EXPECT_GE(flipped, 100u) << c.name;
    EXPECT_GT(hints, 5u) << c.name;
  }
}

// The byte offset of the node pool's first state in a version-1 session of `mesh`
// (hierarchy_io.cpp's layout: magic, version, dMax, aMin, treeTableDepth, then counted arrays).
std::size_t poolOffset(const core::TetMesh& mesh) {
  std::size_t at = 8 + 4 + 4 + 8 + 4;
  at += 8 + mesh.points.size() * sizeof(double);
  at += 8 + mesh.tets.size() * sizeof(mesh.tets[0]);
  at += 8 + mesh.density.size() * sizeof(float);
  at += 8 + mesh.material.size() * sizeof(std::int32_t);
  return at + 8;
}

TEST(SessionVisibility, ASavedSessionWithAFlippedVisibleBitIsRefused) {
  core::ErosionParams p;
  p.dMax = 4;
  const core::TetMesh mesh = core::makeCube12(10.0);
  core::HierarchicalMesh hm(mesh, p);
  for (const core::Capsule& c : handPath(12, {-5, -5, -5}, {5, 5, 5}, 0.8, 1.6, 5)) hm.erode(c);
  const std::string bytes = saved(hm);
  {
    std::istringstream in(bytes);
    EXPECT_NO_THROW(core::HierarchicalMesh::load(in, "ok.tdsession"));
  }
  const std::size_t at = poolOffset(mesh);
  std::uint64_t count = 0;
  std::memcpy(&count, bytes.data() + at - 8, sizeof(count));
  ASSERT_LE(at + 4 * count, bytes.size());
  // A live root-level leaf whose faces show (the untouched roots on the cube's boundary) and a
  // live leaf deep in the cut: flip a bit of each, in its own copy.
  int refused = 0, tried = 0;
  for (std::uint64_t i = 0; i < count && tried < 40; i += 1 + count / 97) {
    std::uint32_t st = 0;
    std::memcpy(&st, bytes.data() + at + 4 * i, sizeof(st));
    if (!hc::isLiveLeaf(st)) continue;
    std::string bad = bytes;
    st ^= 1u << (i % 4);
    std::memcpy(bad.data() + at + 4 * i, &st, sizeof(st));
    ++tried;
    std::istringstream in(bad);
    try {
      core::HierarchicalMesh::load(in, "bad.tdsession");
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.tdsession"), std::string::npos) << msg;
      EXPECT_NE(msg.find("visible"), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      ++refused;
    }
  }
  EXPECT_GT(tried, 20);
  // Roots are never freed, and the cut's blocks are mostly in use: nearly all are refused.
  EXPECT_GE(refused, tried - 2);
}

}  // namespace
}  // namespace tetdrill
