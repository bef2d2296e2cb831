// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-gui's session recording and replay (issue 12) end to end under xvfb-run: a drilled
// stroke saved as .tdrec reopens in the replay dock and, replayed to its end, gives the same
// remaining mesh; half way it gives part of the cut; damaged recordings are one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "gui_test_support.h"
#include "require_display.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

fs::path outDir() { return fs::path(TETDRILL_TEST_OUTPUT) / "gui_replay"; }
fs::path fresh(const std::string& name) { return test::freshPath(outDir(), name); }
test::GuiRun runGui(const std::string& args) {
  return test::runGuiIn(outDir(), TETDRILL_GUI_EXE, args);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

double meshVolume(const fs::path& vtu) { return core::totalVolume(io::readTetMesh(vtu)); }

/// A stroke across the top face of the paper's cube (z = +5 mm), saved as a recording and the
/// drilled mesh. Returns the recording's path.
fs::path recordCubeStroke(const std::string& name, fs::path& drilledVtu) {
  const fs::path csv = outDir() / (name + ".csv");
  fs::create_directories(outDir());
  std::ofstream(csv) << "t,x,y,z\n0,-3.5,-3.5,4.5\n2,0,0,3.5\n4,3.5,2,4.5\n";
  const fs::path rec = fresh(name + ".tdrec");
  drilledVtu = fresh(name + "-drilled.vtu");
  const test::GuiRun r = runGui("cube12 --burr-radius 1.5 --drill " + csv.string() + " --export " +
                                drilledVtu.string() + " --export " + rec.string() + " --quit");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  return rec;
}

TEST(GuiReplay, RecordedStrokeReplaysToTheSameMesh) {
  REQUIRE_DISPLAY();
  fs::path drilled;
  const fs::path rec = recordCubeStroke("stroke", drilled);
  ASSERT_TRUE(fs::exists(rec));
  // What was recorded: the path's 4 s, every step's removed volume adding up to what the
  // exported mesh lost (an independent measure: the remaining sub-tets' volume).
  const core::Recording r = core::readRecording(rec);
  EXPECT_EQ(r.header.source, "gui");
  EXPECT_EQ(r.header.mesh, "cube12");
  EXPECT_EQ(r.header.meshRootTets, 12u);
  ASSERT_GT(r.steps.size(), 4u);
  EXPECT_NEAR(r.steps.back().tS - r.steps.front().tS, 4.0, 0.5);
  const double removed = r.steps.back().cumulativeMm3;
  EXPECT_GT(removed, 20.0);
  EXPECT_NEAR(meshVolume(drilled), 1000.0 - removed, 1e-6);

  // Replayed to its end: the same remaining sub-tets, byte for byte.
  const fs::path replayed = fresh("stroke-replayed.vtu");
  test::GuiRun g = runGui(rec.string() + " --replay-seek end --report --export " +
                          replayed.string() + " --quit");
  ASSERT_EQ(g.exitCode, 0) << g.output;
  EXPECT_NEAR(test::jsonNumber(g.output, "removed_volume_mm3"), removed, 1e-4) << g.output;
  EXPECT_EQ(slurp(replayed), slurp(drilled)) << "the replayed mesh differs";

  // Half way through the recorded steps exactly the steps up to there are applied: seek between
  // the middle step and the next one (times relative to the recording's start; the steps' times
  // depend on how fast the GUI drilled, so the seek time is taken from the recording).
  const std::size_t k = r.steps.size() / 2;
  const double seekS = 0.5 * (r.steps[k - 1].tS + r.steps[k].tS) - r.header.startS;
  g = runGui(rec.string() + " --replay-seek " + std::to_string(seekS) + " --report --quit");
  ASSERT_EQ(g.exitCode, 0) << g.output;
  const double half = test::jsonNumber(g.output, "removed_volume_mm3");
  EXPECT_NEAR(half, r.steps[k - 1].cumulativeMm3, 1e-4) << g.output << " seek " << seekS;
  EXPECT_GT(half, 0.0) << g.output;
  EXPECT_LT(half, removed) << g.output;
  // At its start nothing is removed.
  g = runGui(rec.string() + " --replay-seek 0 --report --quit");
  ASSERT_EQ(g.exitCode, 0) << g.output;
  EXPECT_DOUBLE_EQ(test::jsonNumber(g.output, "removed_volume_mm3"), 0.0) << g.output;
}

TEST(GuiReplay, DamagedRecordingsAreOneLineErrors) {
  REQUIRE_DISPLAY();
  fs::path drilled;
  const fs::path rec = recordCubeStroke("damaged", drilled);
  const std::string text = slurp(rec);
  ASSERT_FALSE(text.empty());
  // Truncated (no end line).
  const fs::path truncated = fresh("truncated.tdrec");
  std::ofstream(truncated) << text.substr(0, text.size() / 2);
  test::GuiRun g = runGui(truncated.string() + " --replay-seek end --report --quit");
  EXPECT_EQ(g.exitCode, 2) << g.output;
  EXPECT_NE(g.output.find("truncated.tdrec"), std::string::npos) << g.output;
  EXPECT_EQ(g.output.find("removed_volume_mm3\": "), std::string::npos) << g.output;
  // Made on another mesh: the header's root count no longer matches cube12.
  const fs::path other = fresh("other-mesh.tdrec");
  std::string changed = text;
  const auto at = changed.find("mesh_root_tets: 12");
  ASSERT_NE(at, std::string::npos);
  changed.replace(at, 18, "mesh_root_tets: 13");
  std::ofstream(other) << changed;
  g = runGui(other.string() + " --quit");
  EXPECT_EQ(g.exitCode, 2) << g.output;
  EXPECT_NE(g.output.find("(another mesh)"), std::string::npos) << g.output;
  // A seek without a recording, and a seek that is no time.
  g = runGui("cube12 --replay-seek end --quit");
  EXPECT_EQ(g.exitCode, 2) << g.output;
  g = runGui(rec.string() + " --replay-seek soon --quit");
  EXPECT_EQ(g.exitCode, 2) << g.output;
  EXPECT_NE(g.output.find("soon"), std::string::npos) << g.output;
}

}  // namespace
}  // namespace tetdrill
