// SPDX-License-Identifier: AGPL-3.0-or-later
// The end of a device session that is still cutting (the render bench's 30 mm plunge ends held
// in the bone): the collision steps after the last GUI frame queued their step surfaces when the
// run returned, and, with a full queue, entries dropped near the end are still owed. A scene
// that leaves them out differs from a from-scratch scene of the final mesh (the bench's
// scratch_differences 754, 38 triangles fewer); shown as DeviceDrill::finish() shows them
// (drained, then the owed cells flushed), it equals it bit for bit, positions and normals,
// smooth cuts and exact faces. Label `render`.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "device_scenes.h"
#include "render_scenes.h"
#include "shown_triangles.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill {
namespace {

struct EndRun {
  std::size_t entriesAtEnd = 0;  ///< queued when the run returned (with the flushes' entries)
  std::size_t differences = 0;   ///< triangles not shared with the from-scratch scene
  std::size_t shown = 0, scratch = 0;
  std::uint64_t dropped = 0, owedAtEnd = 0;
};

EndRun runEndingInBone(bool smooth, int frameSteps, std::size_t capacity, bool showAtEnd) {
  render::BoneScene scene;
  scene.setSmoothCuts(smooth);
  EndRun out;
  test::Cube12SessionEnd end;
  end.inBone = true;
  end.show = showAtEnd;
  const haptics::SimulationStats st = test::runCube12DeviceSession(
      scene, frameSteps, capacity,
      [&](const core::HierarchicalMesh& finalMesh) {
        out.differences = test::differenceFromScratch(scene, finalMesh, out.scratch);
      },
      end, &out.entriesAtEnd);
  out.shown = scene.triangleCount();
  out.dropped = st.surfacesDropped;
  out.owedAtEnd = st.surfaceRootsOwedAtEnd;
  return out;
}

// 300 collision steps, a GUI frame every 8 (or 7): the last 4 (6) steps are still queued when
// the run returns. A tiny queue (2 entries) also leaves cells owed at the end: the flush inside
// the run found the queue full.
TEST(DeviceSessionEnd, StepsAfterTheLastFrameAreShownAndEqualFromScratch) {
  struct Case {
    int frameSteps;
    std::size_t capacity;
  };
  for (const bool smooth : {true, false}) {
    for (const Case c : {Case{8, 256}, Case{7, 256}, Case{8, 2}}) {
      SCOPED_TRACE(std::string(smooth ? "smooth" : "exact") + ", frame steps " +
                   std::to_string(c.frameSteps) + ", queue " + std::to_string(c.capacity));
      const EndRun run = runEndingInBone(smooth, c.frameSteps, c.capacity, true);
      EXPECT_GT(run.entriesAtEnd, 0u);
      if (c.capacity == 2) {
        EXPECT_GT(run.dropped, 0u);
        EXPECT_GT(run.owedAtEnd, 0u);
      }
      EXPECT_GT(run.shown, 1000u);
      EXPECT_EQ(run.differences, 0u) << run.shown << " shown vs " << run.scratch;
      EXPECT_EQ(run.shown, run.scratch);
    }
  }
}

// The check can fail: left out, the last steps' cut is missing from the scene.
TEST(DeviceSessionEnd, LeftOutTheLastStepsDifferFromScratch) {
  for (const bool smooth : {true, false}) {
    SCOPED_TRACE(smooth ? "smooth" : "exact");
    const EndRun run = runEndingInBone(smooth, 8, 256, false);
    EXPECT_GT(run.entriesAtEnd, 0u);
    EXPECT_GT(run.differences, 0u);
  }
}

}  // namespace
}  // namespace tetdrill
