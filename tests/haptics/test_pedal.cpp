// SPDX-License-Identifier: AGPL-3.0-or-later
// Foot pedals (pedal.h): the two shipped profiles (data/devices/pedals) parse recorded report
// bytes; the scripted pedal interpolates; a USB pedal behind a fake transport is found, read and
// unplugged; a pedal that is not connected is one InputError.
#include <gtest/gtest.h>

#include <vector>

#include "fake_hid_transport.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/pedal.h"

namespace tetdrill::haptics {
namespace {

using Bytes = std::vector<std::uint8_t>;
const std::string kDevices = std::string(TETDRILL_SOURCE_DIR) + "/data/devices";

PedalProfile shipped(const std::string& vid) {
  for (const PedalProfile& p : loadPedalProfiles(kDevices + "/pedals"))
    if (p.vid == std::stoul(vid, nullptr, 16)) return p;
  ADD_FAILURE() << "no pedal profile with VID " << vid;
  return {};
}

double levelOf(const Bytes& report, const PedalProfile& p, double before = -1.0) {
  double l = before;
  parsePedalReport(report, p, l);
  return l;
}

TEST(Pedal, TheShippedProfilesParseRecordedReports) {
  const std::vector<PedalProfile> all = loadPedalProfiles(kDevices + "/pedals");
  ASSERT_EQ(all.size(), 2u);
  // Keyboard-style (PCsensor FootSwitch 0c45:7403): boot keyboard reports, no report id.
  const PedalProfile keys = shipped("0c45");
  EXPECT_EQ(keys.kind, PedalKind::kKeys);
  EXPECT_EQ(keys.pid, 0x7403);
  // Recorded: press ('b' = 0x05), release, another key ('a'), 'b' with 'a', a short report.
  const std::vector<Bytes> recorded = {{0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x00, 0x00},
                                       {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},
                                       {0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00},
                                       {0x00, 0x00, 0x04, 0x05, 0x00, 0x00, 0x00, 0x00},
                                       {0x00, 0x00, 0x05}};
  EXPECT_EQ(levelOf(recorded[0], keys), 1.0);
  EXPECT_EQ(levelOf(recorded[1], keys), 0.0);
  EXPECT_EQ(levelOf(recorded[2], keys), 0.0);
  EXPECT_EQ(levelOf(recorded[3], keys), 1.0);
  double unchanged = 0.5;
  EXPECT_FALSE(parsePedalReport(recorded[4], keys, unchanged));
  EXPECT_EQ(unchanged, 0.5);
  // Analog (1209:0003): report id 1, u16 LE 0..1023.
  const PedalProfile axis = shipped("1209");
  EXPECT_EQ(axis.kind, PedalKind::kAxis);
  EXPECT_EQ(levelOf({0x01, 0xFF, 0x03}, axis), 1.0);                      // 1023
  EXPECT_NEAR(levelOf({0x01, 0x00, 0x02}, axis), 512.0 / 1023.0, 1e-12);  // half way
  EXPECT_EQ(levelOf({0x01, 0x0A, 0x00}, axis), 0.0);         // 10: inside the 3 % dead band
  EXPECT_EQ(levelOf({0x01, 0xFF, 0x7F}, axis), 1.0);         // beyond max: clamped
  EXPECT_EQ(levelOf({0x02, 0xFF, 0x03}, axis, 0.25), 0.25);  // another report: unchanged
  EXPECT_EQ(levelOf({0x01, 0xFF}, axis, 0.25), 0.25);        // short
}

TEST(Pedal, BadProfilesAreOneLine) {
  const char* good =
      R"({"name": "p", "vid": "1209", "pid": "0003", "pedal": {"type": "axis", "report_id": 1,
          "report_size": 3, "axis_offset": 1, "axis_bytes": 2, "min": 0, "max": 1023}})";
  EXPECT_NO_THROW(parsePedalProfile(good, "p.json"));
  for (const std::string& bad : {std::string("{"), std::string(R"({"name": "p", "vid": "1209"})"),
                                 std::string(R"({"name": "p", "vid": "1209", "pid": "3",
                                  "pedal": {"type": "knob"}})"),
                                 std::string(R"({"name": "p", "vid": "1209", "pid": "3",
                                  "pedal": {"type": "keys", "key_codes": []}})"),
                                 std::string(R"({"name": "p", "vid": "1209", "pid": "3",
                                  "pedal": {"type": "axis", "report_size": 2, "axis_offset": 1,
                                  "min": 0, "max": 9}})")}) {
    try {
      parsePedalProfile(bad, "p.json");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("p.json: ", 0), 0u) << e.what();
    }
  }
}

TEST(Pedal, ScriptedPedalInterpolatesAndHolds) {
  ScriptedPedal p({{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.5}});
  EXPECT_EQ(p.level(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(p.level(0.25), 0.25);
  EXPECT_DOUBLE_EQ(p.level(1.5), 0.75);
  EXPECT_EQ(p.level(9.0), 0.5);
  EXPECT_THROW(ScriptedPedal({{0.0, 0.0}, {0.0, 1.0}}), InputError);
  EXPECT_THROW(ScriptedPedal({{0.0, 1.5}}), InputError);
}

// A USB pedal at /dev/p (the analog one unless told), with a SpaceMouse plugged in beside it.
std::unique_ptr<HidTransport> pedalTransport(FakeHidTransport::Shared& s,
                                             std::uint16_t vid = 0x1209,
                                             std::uint16_t pid = 0x0003) {
  return std::make_unique<FakeHidTransport>(s, HidDeviceInfo{vid, pid, "/dev/p", "pedal"},
                                            HidDeviceInfo{0x256f, 0xc635, "/dev/a", "spacemouse"});
}

TEST(Pedal, UsbPedalIsFoundReadAndUnplugged) {
  FakeHidTransport::Shared shared;
  shared.reports = {{0x01, 0x00, 0x02}, {0x03, 0x00, 0x00}, {0x01, 0xFF, 0x03}};
  auto src = makePedal("hid:1209:0003", kDevices, pedalTransport(shared));
  auto* pedal = dynamic_cast<HidPedal*>(src.get());
  ASSERT_NE(pedal, nullptr);
  EXPECT_EQ(pedal->level(0.0), 0.0);
  EXPECT_TRUE(pedal->ioStep(0));
  EXPECT_NEAR(pedal->level(0.0), 512.0 / 1023.0, 1e-12);
  EXPECT_TRUE(pedal->ioStep(0));  // another report id: unchanged
  EXPECT_NEAR(pedal->level(0.0), 512.0 / 1023.0, 1e-12);
  EXPECT_TRUE(pedal->ioStep(0));
  EXPECT_EQ(pedal->level(0.0), 1.0);
  shared.plugged = false;
  EXPECT_FALSE(pedal->ioStep(0));
  EXPECT_EQ(pedal->level(0.0), 0.0) << "an unplugged pedal stops the drill";
  // The first pedal of any profile ("hid"); the keyboard-style one by its VID:PID.
  shared.plugged = true;
  EXPECT_NE(makePedal("hid", kDevices, pedalTransport(shared)), nullptr);
  EXPECT_NE(makePedal("hid:0c45:7403", kDevices, pedalTransport(shared, 0x0c45, 0x7403)), nullptr);
}

TEST(Pedal, NotFoundIsOneInputError) {
  FakeHidTransport::Shared shared;
  shared.plugged = false;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"hid:1209:0003", "pedal: no foot pedal 1209:0003 connected"},
      {"hid", "pedal: no foot pedal connected"},
      {"hid:dead:beef", "pedal: no pedal profile for dead:beef"},
      {"hid:xyz", "pedal: 'xyz' is not VID:PID"},
      {"usb", "pedal: unknown pedal 'usb'"},
      {"scripted:/nonexistent/p.csv", "pedal: script '/nonexistent/p.csv' not found"}};
  for (const auto& [spec, msg] : cases) {
    try {
      makePedal(spec, kDevices, pedalTransport(shared));
      ADD_FAILURE() << spec;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(msg, 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace tetdrill::haptics
