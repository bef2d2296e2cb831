// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include "tetdrill/core/subdivision_scheme.h"

namespace tetdrill::core {
namespace {

// Crossing a face twice (there and back) returns to the starting node and face.
TEST(TreeTable, CrossChildIsAnInvolution) {
  const std::array<std::uint8_t, 4> identity = {0, 1, 2, 3};
  for (int c = 0; c < 8; ++c) {
    for (int f = 0; f < 4; ++f) {
      const auto& cf = scheme::tables().childFace[c][f];
      if (cf.parentFace < 0) continue;
      // A mirror neighbour: the same parent across face g, with the identity vertex map.
      const auto link = scheme::crossChild(identity, cf.parentFace, scheme::kChildVertices[c], f);
      EXPECT_EQ(link.child, c);
      EXPECT_EQ(link.vmap[f], f);
    }
  }
}

}  // namespace
}  // namespace tetdrill::core
