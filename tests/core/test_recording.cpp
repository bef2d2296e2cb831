// SPDX-License-Identifier: AGPL-3.0-or-later
// The `.tdrec` format: a hand-written file reads to the values it spells out, write/read keeps
// every double bit for bit, and every kind of damage is one InputError naming file and line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "tetdrill/core/error.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/tool_path.h"

namespace tetdrill::core {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  const fs::path d =
      fs::temp_directory_path() / ("tetdrill-rec-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Written by hand from doc/03-formats.md, not by the writer.
const char* kHandWritten =
    "TETDRILL-RECORDING 1\n"
    "source: drill\n"
    "mesh: cube12\n"
    "mesh_root_tets: 12\n"
    "mesh_volume_mm3: 1000\n"
    "dmax: 4\n"
    "burr_radius_mm: 1.5\n"
    "structure: 79=spinal%2Ccord\n"
    "structure: 52\n"
    "future_key: kept\n"
    "end_header\n"
    "S,0,0,1,2,3,1,2,3,1.5,0,0,1,1,1,0,0,0,0,0.25,0.25\n"
    "E,0,facial nerve%2C left,approaching,clear,1.75,1,2,3\n"
    "S,1,0.5,1,2,3,4,2,3,1.5,0,0,1,1,2,0.125,0.5,-1,2,0.5,0.75\n"
    "\n"
    "F,0.0625\n"
    "end,2,1\n";

TEST(Recording, HandWrittenFileReadsToItsValues) {
  const fs::path p = tempDir() / "hand.tdrec";
  writeText(p, kHandWritten);
  const Recording r = readRecording(p);
  EXPECT_EQ(r.header.source, "drill");
  EXPECT_EQ(r.header.mesh, "cube12");
  EXPECT_EQ(r.header.meshRootTets, 12u);
  EXPECT_EQ(r.header.meshVolumeMm3, 1000.0);
  EXPECT_EQ(r.header.dMax, 4);
  EXPECT_EQ(r.header.burrRadiusMm, 1.5);
  EXPECT_FALSE(r.header.forces);
  EXPECT_EQ(r.header.startS, 0.0);  // absent: the default
  ASSERT_EQ(r.header.structureChoices.size(), 2u);
  EXPECT_EQ(r.header.structureChoices[0], "79=spinal,cord");
  ASSERT_EQ(r.header.extra.size(), 1u);
  EXPECT_EQ(r.header.extra[0].first, "future_key");
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[1].tS, 0.5);
  EXPECT_EQ(r.steps[1].burr.b[0], 4.0);
  EXPECT_EQ(r.steps[1].erosion, StepErosion::Budget);
  EXPECT_EQ(r.steps[1].energyJ, 0.125);
  EXPECT_EQ(r.steps[1].forceN[1], -1.0);
  EXPECT_EQ(r.steps[1].cumulativeMm3, 0.75);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].structure, "facial nerve, left");
  EXPECT_EQ(r.events[0].level, WarningLevel::Approaching);
  EXPECT_EQ(r.events[0].distanceMm, 1.75);
  EXPECT_TRUE(r.hasFragments);
  EXPECT_EQ(r.fragmentsRemovedMm3, 0.0625);
}

TEST(Recording, WriteReadKeepsEveryDoubleBitForBit) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  Recording rec;
  rec.header.source = "simulate";
  rec.header.mesh = "dir with spaces/bone: left.vtu";
  rec.header.meshRootTets = 345;
  rec.header.meshVolumeMm3 = 1.0 / 3.0;
  rec.header.burrRadiusMm = 2.0;
  rec.header.forces = true;
  rec.header.labelMap = "seg%1.nii.gz";
  rec.header.protect = true;
  rec.header.startS = 0.1 + 0.2;
  double cumulative = 0.0;
  for (int i = 0; i < 200; ++i) {
    RecordedStep s;
    s.tS = i * 0.004;
    s.burr = {{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.5 + std::abs(u(rng))};
    s.axis = {u(rng), u(rng), u(rng)};
    s.spinning = i % 3 != 0;
    s.erosion = static_cast<StepErosion>(i % 3);
    s.energyJ = std::abs(u(rng)) * 1e-7;
    s.forceN = {u(rng) * 1e-3, u(rng), 5e-324};
    s.removedMm3 = std::abs(u(rng)) / 7.0;
    cumulative += s.removedMm3;
    rec.steps.push_back(s);
    if (i % 50 == 0) {
      rec.events.push_back({static_cast<std::size_t>(i), "cord", WarningLevel::Touching,
                            WarningLevel::InsideMargin, -0.1 * i, s.burr.a});
    }
  }
  const fs::path p = tempDir() / "round.tdrec";
  writeRecording(p, rec);
  const Recording r = readRecording(p);
  EXPECT_EQ(r.header.mesh, rec.header.mesh);
  EXPECT_EQ(r.header.labelMap, rec.header.labelMap);
  EXPECT_TRUE(r.header.protect);
  EXPECT_EQ(r.header.startS, 0.1 + 0.2);
  EXPECT_EQ(r.header.meshVolumeMm3, 1.0 / 3.0);
  ASSERT_EQ(r.steps.size(), rec.steps.size());
  for (std::size_t i = 0; i < r.steps.size(); ++i) {
    const RecordedStep& a = rec.steps[i];
    const RecordedStep& b = r.steps[i];
    EXPECT_EQ(std::memcmp(&a.burr, &b.burr, sizeof a.burr), 0) << i;
    EXPECT_EQ(a.axis, b.axis);
    EXPECT_EQ(a.forceN, b.forceN);
    EXPECT_EQ(a.energyJ, b.energyJ);
    EXPECT_EQ(a.removedMm3, b.removedMm3);
    EXPECT_EQ(a.erosion, b.erosion);
    EXPECT_EQ(a.spinning, b.spinning);
  }
  EXPECT_EQ(r.steps.back().cumulativeMm3, cumulative);
  ASSERT_EQ(r.events.size(), 4u);
  EXPECT_EQ(r.events[3].step, 150u);
  EXPECT_EQ(r.events[3].distanceMm, -15.0);
}

TEST(Recording, WriterLeavesNothingWithoutClose) {
  const fs::path dir = tempDir() / "unclosed";
  fs::create_directories(dir);
  {
    RecordingHeader h;
    h.source = "gui";
    h.mesh = "cube12";
    h.meshRootTets = 12;
    h.meshVolumeMm3 = 1000;
    h.burrRadiusMm = 1;
    RecordingWriter w(dir / "a.tdrec", h);
    w.step(RecordedStep{});
    EXPECT_THROW(w.event(RecordedEvent{5, "x"}), InputError);
  }
  EXPECT_TRUE(fs::is_empty(dir));
  RecordingHeader bad;
  bad.source = "browser";
  EXPECT_THROW(RecordingWriter(dir / "b.tdrec", bad), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

/// The first line of a damaged copy's error.
std::string errorOf(const std::string& text) {
  const fs::path p = tempDir() / "bad.tdrec";
  writeText(p, text);
  try {
    (void)readRecording(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Recording, DamageIsOneLineNamingFileAndLine) {
  const std::string good = kHandWritten;
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {"", "empty file"},
      {"hello\n", "bad.tdrec:1: not a TetDrill recording"},
      {replaced(good, "RECORDING 1", "RECORDING 2"), ":1: recording version 2"},
      {replaced(good, "dmax: 4", "dmax: 4x"), ":6: dmax '4x' is not a whole number"},
      {replaced(good, "dmax: 4\n", "dmax: 4\ndmax: 5\n"), ":7: header key 'dmax' twice"},
      {replaced(good, "source: drill\n", ""), "header lacks 'source'"},
      {replaced(good, "mesh_volume_mm3: 1000", "mesh_volume_mm3: nan"), "not a finite number"},
      {replaced(good, "S,1,0.5", "S,2,0.5"), ":14: step 2 out of order"},
      {replaced(good, "S,1,0.5", "S,1,-0.5"), ":14: time goes backwards"},
      {replaced(good, "0.5,0.75\n", "0.5,0.8\n"), ":14: cumulative_mm3 0.8 is not the sum"},
      {replaced(good, "E,0,", "E,1,"), ":13: event of step 1 before that step's row"},
      {replaced(good, "approaching,clear", "near,clear"), "unknown warning level 'near'"},
      {replaced(good, "end,2,1\n", ""), "truncated (no 'end' line"},
      {replaced(good, "end,2,1", "end,3,1"), "truncated or edited"},
      {good + "S,2,1,0,0,0,0,0,0,1,0,0,1,1,1,0,0,0,0,0,0.75\n", "text after the 'end' line"},
      {good.substr(0, good.find("end_header")), "no 'end_header' line"},
      {replaced(good, "%2Ccord", "%2"), "escape"},
      {replaced(good, "1,2,0.125", "1,3,0.125"), "erode must be 0, 1 or 2"},
      {replaced(good, "S,1,0.5,1,2,3,4", "S,1,0.5,1,2,3"), "step row has 20 cells"},
      {replaced(good, "F,0.0625", "X,1"), "unknown row kind 'X'"},
      {replaced(good, "S,1,0.5", "B,0,diamond:2,1,0.15\nS,1,0.5"),
       ":14: burr change of step 0 is not just before that step's row"},
      {replaced(good, "S,1,0.5", "B,1,diamond:2,0,0.15\nS,1,0.5"), "radius_mm must be > 0"},
      {replaced(good, "S,1,0.5", "B,1,diamond:2,1\nS,1,0.5"), "burr row has 4 cells"},
      {replaced(good, "end,2,1", "B,2,diamond:2,1,0.15\nend,2,1"), "burr row after the fragments"},
  };
  for (const Case& c : cases) {
    const std::string e = errorOf(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nexpected: " << c.expect;
    EXPECT_NE(e.find("bad.tdrec"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

// Burr changes (the GUI's burr rack): B rows by step, read back as written; the burr in force at
// each step; a file without them (every file before them) still reads, its steps cut with the
// header's burr.
TEST(Recording, BurrChangesReadBackByStep) {
  const fs::path dir = tempDir();
  {
    const Recording old = readRecording([&] {
      writeText(dir / "old.tdrec", kHandWritten);
      return dir / "old.tdrec";
    }());
    EXPECT_TRUE(old.burrs.empty());
    EXPECT_EQ(old.header.burr, "");
    EXPECT_EQ(burrAtStep(old, 1), nullptr);
    EXPECT_EQ(specificEnergyAtStep(old, 1), old.header.specificEnergyJPerMm3);
  }
  Recording rec;
  rec.header.source = "gui";
  rec.header.mesh = "cube12";
  rec.header.meshRootTets = 12;
  rec.header.meshVolumeMm3 = 1000.0;
  rec.header.burrRadiusMm = 2.0;
  rec.header.burr = "cutting:4";
  rec.header.specificEnergyJPerMm3 = 0.05;
  for (int i = 0; i < 5; ++i) {
    RecordedStep s;
    s.tS = 0.1 * i;
    s.burr = {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, i < 2 ? 2.0 : 0.5};
    s.removedMm3 = 0.25;
    rec.steps.push_back(s);
  }
  rec.burrs.push_back({2, "diamond:1", 0.5, 0.15});
  rec.burrs.push_back({4, "diamond,odd", 0.5, 0.2});  // a comma in the id is escaped
  rec.burrs.push_back({5, "cutting:6", 3.0, 0.05});   // after the last step
  writeRecording(dir / "burrs.tdrec", rec);
  const Recording back = readRecording(dir / "burrs.tdrec");
  EXPECT_EQ(back.header.burr, "cutting:4");
  ASSERT_EQ(back.burrs.size(), 3u);
  const std::string expect[] = {"cutting:4", "cutting:4", "diamond:1", "diamond:1", "diamond,odd"};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(burrIdAtStep(back, i), expect[i]) << i;
  EXPECT_EQ(specificEnergyAtStep(back, 1), 0.05);
  EXPECT_EQ(specificEnergyAtStep(back, 3), 0.15);
  EXPECT_EQ(specificEnergyAtStep(back, 4), 0.2);
  EXPECT_EQ(back.burrs[2].step, 5u);
  EXPECT_EQ(back.burrs[2].radiusMm, 3.0);
  // The writer refuses a change out of step.
  RecordingWriter w(dir / "w.tdrec", rec.header);
  EXPECT_THROW(w.burr({1, "x", 1.0, 0.05}), InputError);
}

TEST(Recording, GarbageNeverCrashes) {
  std::mt19937 rng(7);
  const std::string good = kHandWritten;
  for (int i = 0; i < 500; ++i) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          s.erase(at, 1 + rng() % 8);
          break;
        default:
          s.insert(at, 1, ",%\n0-"[rng() % 5]);
          break;
      }
      if (s.empty()) s = "x";
    }
    const fs::path p = tempDir() / "garbage.tdrec";
    writeText(p, s);
    try {
      (void)readRecording(p);
    } catch (const InputError&) {
    }
  }
}

TEST(Recording, SweepCapsuleTimesMatchSweepCapsules) {
  const std::vector<ToolPlacement> path = {
      {0.0, {0, 0, 0}, 0}, {1.0, {10, 0, 0}, 0}, {1.5, {10, 0.5, 0}, 0}, {3.0, {10, 0.5, 7}, 0}};
  const auto caps = sweepCapsules(path, 2.0, 2.0);
  const auto times = sweepCapsuleTimes(path, 2.0);
  ASSERT_EQ(times.size(), caps.size());
  // 10 mm in 5 pieces over 1 s, 0.5 mm in one, 7 mm in 4 over 1.5 s (by hand).
  ASSERT_EQ(times.size(), 10u);
  EXPECT_DOUBLE_EQ(times[0], 0.2);
  EXPECT_EQ(times[4], 1.0);
  EXPECT_EQ(times[5], 1.5);
  EXPECT_DOUBLE_EQ(times[6], 1.875);
  EXPECT_EQ(times[9], 3.0);
  EXPECT_EQ(sweepCapsuleTimes({{0.25, {1, 2, 3}, 0}}, 2.0), std::vector<double>{0.25});
}

}  // namespace
}  // namespace tetdrill::core
