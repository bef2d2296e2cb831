// SPDX-License-Identifier: AGPL-3.0-or-later
// Queries on session recordings (recording.h); the format itself is written by
// recording_writer.cpp and read by recording_reader.cpp.
#include "tetdrill/core/recording.h"

#include <cmath>

#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

const RecordedBurr* burrAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* found = nullptr;
  for (const RecordedBurr& b : recording.burrs) {
    if (b.step > step) break;
    found = &b;
  }
  return found;
}

std::string burrIdAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* b = burrAtStep(recording, step);
  return b != nullptr ? b->id : recording.header.burr;
}

double specificEnergyAtStep(const Recording& recording, std::size_t step) {
  const RecordedBurr* b = burrAtStep(recording, step);
  return b != nullptr ? b->specificEnergyJPerMm3 : recording.header.specificEnergyJPerMm3;
}

bool isRecordingSource(const std::string& source) {
  return source == "gui" || source == "drill" || source == "simulate";
}

std::vector<double> sweepCapsuleTimes(const std::vector<ToolPlacement>& path, double maxSegmentMm) {
  std::vector<double> out;
  if (path.empty()) return out;
  if (path.size() == 1) return {path[0].t};
  for (std::size_t i = 1; i < path.size(); ++i) {
    // The same segment count as sweepCapsules (tool_path.cpp).
    const double len = dist(path[i].center, path[i - 1].center);
    std::size_t n = 1;
    if (maxSegmentMm > 0 && len > maxSegmentMm) {
      n = static_cast<std::size_t>(std::ceil(len / maxSegmentMm));
    }
    const double t0 = path[i - 1].t;
    const double t1 = path[i].t;
    for (std::size_t k = 0; k < n; ++k) {
      out.push_back(
          k + 1 == n ? t1 : t0 + static_cast<double>(k + 1) / static_cast<double>(n) * (t1 - t0));
    }
  }
  return out;
}

}  // namespace tetdrill::core
