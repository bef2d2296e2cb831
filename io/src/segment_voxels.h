// SPDX-License-Identifier: AGPL-3.0-or-later
// inSegment: one voxel of a structure's layer, with background beyond the map (io-internal).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tetdrill/io/label_map.h"

namespace tetdrill::io {

/// Whether voxel q of `layer` (one of labels.layers) holds `label`. q may lie outside the label
/// map (the padded boxes around a structure): background there.
inline bool inSegment(const LabelVolume& labels, const std::vector<std::int32_t>& layer,
                      const std::array<long long, 3>& q, std::int32_t label) {
  for (int a = 0; a < 3; ++a) {
    if (q[a] < 0 || q[a] >= static_cast<long long>(labels.size[a])) return false;
  }
  return layer[labels.index(static_cast<std::size_t>(q[0]), static_cast<std::size_t>(q[1]),
                            static_cast<std::size_t>(q[2]))] == label;
}

}  // namespace tetdrill::io
