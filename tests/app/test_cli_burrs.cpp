// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill simulate --burr/--pedal` end to end (issue 13): on the same script the diamond burr
// removes less than the cutting burr of the same size, both in the stats with the drill's mean
// speed and stalled time; the burr is recorded with the session and the recording replays; the
// spin follows a scripted pedal; bad input (unknown burr, malformed or incomplete catalogue,
// pedal not found) is one line naming the problem, exit 2, no output written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"

namespace fs = std::filesystem;

namespace tetdrill::test {
namespace {

fs::path dirFor(const std::string& name) { return processDir("burr-cli", name); }

// Spinning, down into the cube (top face z = 5) and across, over 2 s.
constexpr const char* kScript =
    "t,x,y,z,buttons\n0,0,0,9,1\n0.5,0,0,5.5,1\n1.0,0,0,3.5,1\n2.0,2,1,3.5,1\n";

nlohmann::json simulate(const fs::path& d, const std::string& name, const std::string& extra) {
  const CliRun r = run("simulate --mesh cube12 --device scripted:" + (d / "device.csv").string() +
                           " --dmax 4 --stats " + q(d / (name + ".json")) + " " + extra,
                       d);
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return {};
  return nlohmann::json::parse(readFile(d / (name + ".json")));
}

TEST(SimulateBurrs, DiamondRemovesLessThanCuttingOnTheSameScript) {
  const fs::path d = dirFor("compare");
  writeFile(d / "device.csv", kScript);
  const auto cut = simulate(d, "cutting", "--burr cutting:2");
  const auto dia = simulate(d, "diamond", "--burr diamond:2");
  ASSERT_TRUE(cut.is_object() && dia.is_object());
  EXPECT_EQ(cut["burr"]["id"], "cutting:2");
  EXPECT_EQ(dia["burr"]["id"], "diamond:2");
  const double c = cut["removed_volume_mm3"].get<double>();
  const double m = dia["removed_volume_mm3"].get<double>();
  EXPECT_GT(m, 0.0);
  EXPECT_LT(m, 0.8 * c) << "diamond " << m << " mm^3, cutting " << c << " mm^3";
  for (const auto* j : {&cut, &dia}) {
    EXPECT_GT((*j)["drill"]["mean_rpm"].get<double>(), 10000.0);
    EXPECT_GE((*j)["drill"]["time_stalled_s"].get<double>(), 0.0);
    EXPECT_EQ((*j)["drill"]["pedal"], "spin button");
    EXPECT_LE((*j)["max_force_n"].get<double>(), (*j)["force_limit_n"].get<double>() + 1e-9);
  }
  // Without --burr: no drill keys, as before.
  const auto plain = simulate(d, "plain", "");
  EXPECT_FALSE(plain.contains("burr"));
  EXPECT_FALSE(plain.contains("drill"));
  fs::remove_all(d);
}

// The collision loop's erosion threads: as given, or auto (1 or 2) by default; in the stats.
TEST(SimulateBurrs, ErosionThreadsAreInTheStats) {
  const fs::path d = dirFor("threads");
  writeFile(d / "device.csv", kScript);
  const auto three = simulate(d, "three", "--threads 3");
  const auto byDefault = simulate(d, "auto", "");
  ASSERT_TRUE(three.is_object() && byDefault.is_object());
  EXPECT_EQ(three.value("erosion_threads", -1), 3);
  const int a = byDefault.value("erosion_threads", -1);
  EXPECT_TRUE(a == 1 || a == 2) << a;
  EXPECT_GT(three["removed_volume_mm3"].get<double>(), 0.0);
  fs::remove_all(d);
}

TEST(SimulateBurrs, TheBurrIsRecordedAndTheSessionReplays) {
  const fs::path d = dirFor("record");
  writeFile(d / "device.csv", kScript);
  const auto s = simulate(d, "sim", "--burr diamond:3 --record-session " + q(d / "s.tdrec"));
  ASSERT_TRUE(s.is_object());
  const std::string rec = readFile(d / "s.tdrec");
  EXPECT_NE(rec.find("\nburr: diamond:3\n"), std::string::npos);
  EXPECT_NE(rec.find("\nburr_radius_mm: 1.5\n"), std::string::npos);
  EXPECT_NE(rec.find("\nspecific_energy_j_per_mm3: 0.15\n"), std::string::npos);
  const CliRun r = run("replay " + q(d / "s.tdrec") + " -o " + q(d / "replayed.vtu") + " --stats " +
                           q(d / "replayed.json"),
                       d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rep = nlohmann::json::parse(readFile(d / "replayed.json"));
  EXPECT_TRUE(rep["identical_to_recording"].get<bool>());
  fs::remove_all(d);
}

TEST(SimulateBurrs, SpinFollowsAScriptedPedal) {
  const fs::path d = dirFor("pedal");
  // In the air above the cube for 2 s: no load, so the speed is the pedal's level times 80000
  // rpm after the spin-up (tau 0.15 s).
  writeFile(d / "device.csv", "t,x,y,z,buttons\n0,0,0,20,1\n2,0,0,20,1\n");
  writeFile(d / "half.csv", "t,level\n0,0.5\n");
  writeFile(d / "full.csv", "t,level\n0,1\n");
  writeFile(d / "off.csv", "t,level\n0,0\n");
  const auto half = simulate(d, "half", "--pedal scripted:" + (d / "half.csv").string());
  const auto full = simulate(d, "full", "--pedal scripted:" + (d / "full.csv").string());
  const auto off = simulate(d, "off", "--pedal scripted:" + (d / "off.csv").string());
  ASSERT_TRUE(half.is_object() && full.is_object() && off.is_object());
  const double h = half["drill"]["mean_rpm"].get<double>();
  const double f = full["drill"]["mean_rpm"].get<double>();
  // Mean of 80000 (1 - e^(-t/0.15)) over 2 s: 80000 (1 - 0.15/2) = 74000 (e^(-13) neglected).
  EXPECT_NEAR(f, 74000.0, 2000.0);
  EXPECT_NEAR(h / f, 0.5, 0.02);
  EXPECT_EQ(off["drill"]["mean_rpm"].get<double>(), 0.0);
  EXPECT_NE(full["drill"]["pedal"].get<std::string>().find("full.csv"), std::string::npos);
  fs::remove_all(d);
}

TEST(SimulateBurrs, BadInputIsOneLineExit2AndNoOutput) {
  const fs::path d = dirFor("bad");
  writeFile(d / "device.csv", kScript);
  const std::string base =
      "simulate --mesh cube12 --device scripted:" + (d / "device.csv").string() + " --stats " +
      q(d / "out.json") + " ";
  const std::string good =
      R"({"format": "tetdrill-burrs 1", "type": "cutting", "burrs": [{"diameter_mm": 2,
      "specific_energy_j_per_mm3": 0.05, "friction": 0.25, "stiffness_n_per_mm": 0.8,
      "sound": {"harmonics": [1], "noise": 0.1, "pitch_drop": 0.3}}]})";
  auto catalogue = [&](const std::string& name, const std::string& text) {
    const fs::path c = d / name;
    fs::create_directories(c);
    writeFile(c / "cutting.json", text);
    return c;
  };
  const fs::path malformed = catalogue("malformed", "{\"format\": \"tetdrill-burrs 1\",");
  std::string missing = good;
  missing.replace(missing.find("\"friction\": 0.25, "), 18, "");
  std::string negative = good;
  negative.replace(negative.find("0.8"), 3, "-0.8");
  const fs::path missingDir = catalogue("missing", missing);
  const fs::path negativeDir = catalogue("negative", negative);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--burr cutting:7", "--burr: unknown burr 'cutting:7' (known: cutting:1,"},
      {"--burr steel:2", "--burr: 'steel:2' is not TYPE:DIAMETER"},
      {"--burr cutting:2 --burrs " + q(malformed),
       (malformed / "cutting.json").string() + ": not valid JSON"},
      {"--burr cutting:2 --burrs " + q(missingDir),
       (missingDir / "cutting.json").string() + ": burrs[0]: missing 'friction'"},
      {"--burr cutting:2 --burrs " + q(negativeDir),
       (negativeDir / "cutting.json").string() + ": burrs[0]: 'stiffness_n_per_mm' is -0.8"},
      {"--burr cutting:2 --burrs " + q(d / "nowhere"), "--burrs: '"},
      {"--pedal hid:1209:0003", "--pedal: no foot pedal 1209:0003 connected"},
      {"--pedal hid:dead:beef", "--pedal: no pedal profile for dead:beef"},
      {"--pedal scripted:" + (d / "none.csv").string(), "--pedal: script '"},
      {"--pedal usb", "--pedal: unknown pedal 'usb'"},
      {"--max-rpm 90000", "--max-rpm: needs --burr or --pedal"},
      {"--threads 0", "--threads: must be auto or an integer in 1..64, got '0'"},
  };
  for (const auto& [args, msg] : cases) {
    const CliRun r = run(base + args, d);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(msg), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "out.json")) << args;
  }
  fs::remove_all(d);
}

// `tetdrill drill --burr` (issue 13): the burr gives the radius (a 4 mm burr cuts a ball of
// radius 2 mm: the same volume as --radius 2), --radius wins when both are given, the burr's id is
// in the stats and the recording header; bad burrs are one line, exit 2, nothing written.
TEST(DrillBurrs, BurrGivesTheRadiusUnlessRadiusIsGiven) {
  const fs::path d = dirFor("drill");
  auto drill = [&](const std::string& name, const std::string& extra) {
    const CliRun r =
        run("drill --mesh cube12 --at 0,0,5 --dmax 4 --surface " + q(d / (name + ".vtp")) +
                " --stats " + q(d / (name + ".json")) + " " + extra,
            d);
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code != 0) return nlohmann::json{};
    return nlohmann::json::parse(readFile(d / (name + ".json")));
  };
  const nlohmann::json burr =
      drill("burr", "--burr cutting:4 --record-session " + q(d / "burr.tdrec"));
  const nlohmann::json radius = drill("radius", "--radius 2");
  const nlohmann::json both = drill("both", "--burr cutting:4 --radius 1");
  const nlohmann::json one = drill("one", "--radius 1");
  ASSERT_FALSE(burr.empty() || radius.empty() || both.empty() || one.empty());
  EXPECT_EQ(burr["parameters"]["radius_mm"], 2.0);
  EXPECT_EQ(burr["parameters"]["burr"], "cutting:4");
  EXPECT_FALSE(radius["parameters"].contains("burr"));
  EXPECT_EQ(burr["removed_volume_mm3"], radius["removed_volume_mm3"]);
  EXPECT_EQ(both["parameters"]["radius_mm"], 1.0);
  EXPECT_EQ(both["removed_volume_mm3"], one["removed_volume_mm3"]);
  EXPECT_LT(one["removed_volume_mm3"].get<double>(), radius["removed_volume_mm3"].get<double>());
  EXPECT_NE(readFile(d / "burr.tdrec").find("\nburr: cutting:4\n"), std::string::npos);

  const std::string base = "drill --mesh cube12 --at 0,0,5 --surface " + q(d / "bad.vtp") + " ";
  fs::create_directories(d / "malformed");
  writeFile(d / "malformed" / "cutting.json", "{\"format\": \"tetdrill-burrs 1\",");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--burr cutting:7", "--burr: unknown burr 'cutting:7' (known: cutting:1,"},
      {"--burr steel:2", "--burr: 'steel:2' is not TYPE:DIAMETER"},
      {"--burr cutting:2 --burrs " + q(d / "malformed"),
       (d / "malformed" / "cutting.json").string() + ": not valid JSON"},
      {"--burrs " + q(d / "malformed"), "--burrs: needs --burr"},
      {"", "give --radius MM or --burr TYPE:MM"},
  };
  for (const auto& [args, msg] : cases) {
    const CliRun r = run(base + args, d);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(msg), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "bad.vtp")) << args;
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace tetdrill::test
