// SPDX-License-Identifier: AGPL-3.0-or-later
// HID: report parsing and force encoding with recorded bytes, device profiles, hot-plug and unplug
// through a fake transport, and hidapi enumeration on a machine without HID devices.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "alloc_counter.h"
#include "fake_hid_transport.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/hid.h"

namespace tetdrill::haptics {
namespace {

using Bytes = std::vector<std::uint8_t>;

const std::string kDevices = std::string(TETDRILL_SOURCE_DIR) + "/data/devices";

DeviceProfile profileNamed(const std::string& file) {
  return loadDeviceProfile(kDevices + "/" + file);
}

TEST(HidReports, SplitLayoutTranslationRotationButtons) {
  const DeviceProfile p = profileNamed("3dconnexion-spacenavigator.json");
  EXPECT_EQ(p.vid, 0x046d);
  EXPECT_EQ(p.pid, 0xc626);
  SixDofState s;
  // Recorded SpaceNavigator reports: push right/away, twist, press the left button.
  const Bytes tr{0x01, 0x2c, 0x00, 0xd4, 0xfe, 0x5e, 0x01};
  const Bytes rot{0x02, 0xf6, 0xff, 0x0a, 0x00, 0x00, 0x00};
  const Bytes btn{0x03, 0x01, 0x00};
  EXPECT_EQ(parseSixDofReport(tr, p, s), kTranslation);
  EXPECT_EQ(s.translation[0], 44);
  EXPECT_EQ(s.translation[1], -300);
  EXPECT_EQ(s.translation[2], 350);
  EXPECT_EQ(parseSixDofReport(rot, p, s), kRotation);
  EXPECT_EQ(s.rotation[0], -10);
  EXPECT_EQ(s.rotation[1], 10);
  EXPECT_EQ(parseSixDofReport(btn, p, s), kButtons);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_EQ(s.translation[0], 44);  // other parts untouched
  // Truncated or unknown reports change nothing.
  SixDofState before = s;
  EXPECT_EQ(parseSixDofReport(Bytes{0x01, 0x10, 0x00}, p, s), kNothing);
  EXPECT_EQ(parseSixDofReport(Bytes{0x17, 1, 2, 3, 4, 5, 6}, p, s), kNothing);
  EXPECT_EQ(parseSixDofReport(Bytes{}, p, s), kNothing);
  EXPECT_EQ(s.translation, before.translation);
  // Deflection: axis signs of the profile, dead band, clamping to [-1, 1].
  const Vec3 d = deflection(s, p);
  EXPECT_NEAR(d[0], 44.0 / 350.0, 1e-12);
  EXPECT_NEAR(d[1], 300.0 / 350.0, 1e-12);
  EXPECT_NEAR(d[2], -1.0, 1e-12);
  SixDofState small;
  small.translation = {5, -5, 1000};
  const Vec3 e = deflection(small, p);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[2], -1.0);
}

TEST(HidReports, SingleLayoutSixAxesInOneReport) {
  const DeviceProfile p = profileNamed("3dconnexion-spacemouse-compact.json");
  EXPECT_EQ(p.layout, ReportLayout::kSingle);
  SixDofState s;
  const Bytes r{0x01, 0x64, 0x00, 0x9c, 0xff, 0x00, 0x00, 0x01, 0x00, 0x02, 0x00, 0xfd, 0xff};
  EXPECT_EQ(parseSixDofReport(r, p, s), kTranslation | kRotation);
  EXPECT_EQ(s.translation[0], 100);
  EXPECT_EQ(s.translation[1], -100);
  EXPECT_EQ(s.rotation[0], 1);
  EXPECT_EQ(s.rotation[2], -3);
  EXPECT_EQ(parseSixDofReport(Bytes{0x02, 0, 0, 0, 0, 0, 0}, p, s), kNothing);  // no report 2
  EXPECT_EQ(parseSixDofReport(Bytes{0x03, 0x02, 0x00}, p, s), kButtons);
  EXPECT_EQ(s.buttons, 2u);
}

TEST(HidReports, AxesForceEncodingIsClampedToTheLimit) {
  const DeviceProfile p = profileNamed("generic-3dof-force.json");
  ASSERT_EQ(p.force, ForceOutputKind::kAxes);
  HidReport r = encodeAxesForce(p, {1.0, -0.5, 0.25});
  ASSERT_EQ(r.size, 7u);
  const Bytes want{0x02, 0xe8, 0x03, 0x0c, 0xfe, 0xfa, 0x00};  // 1000, -500, 250
  EXPECT_EQ(Bytes(r.bytes.begin(), r.bytes.begin() + 7), want);
  // 10 N along x is clamped to the profile's 3.3 N.
  r = encodeAxesForce(p, {10.0, 0.0, 0.0});
  const auto fx = static_cast<std::int16_t>(r.bytes[1] | (r.bytes[2] << 8));
  EXPECT_EQ(fx, 3300);
  r = encodeAxesForce(p, {NAN, 0.0, 0.0});
  EXPECT_EQ(r.bytes[1], 0);
  EXPECT_EQ(r.bytes[2], 0);
}

TEST(HidReports, PidConstantForceReports) {
  const DeviceProfile p = profileNamed("generic-hid-pid-constant-force.json");
  ASSERT_EQ(p.force, ForceOutputKind::kPidConstantForce);
  // 1 N along +x: direction 90 degrees = 64/256, magnitude 5000.
  auto reps = encodePidConstantForce(p, {1.0, 0.0, 0.7});
  const Bytes setEffect{0x01, 0x01, 0x01, 0xff, 0xff, 0, 0, 0, 0, 0xff, 0xff, 0x03, 64, 0};
  EXPECT_EQ(Bytes(reps[0].bytes.begin(), reps[0].bytes.begin() + reps[0].size), setEffect);
  const Bytes constant{0x05, 0x01, 0x88, 0x13};  // 5000
  EXPECT_EQ(Bytes(reps[1].bytes.begin(), reps[1].bytes.begin() + reps[1].size), constant);
  // -y: 180 degrees; 5 N clamps to the 2 N limit -> 10000 (the logical maximum).
  reps = encodePidConstantForce(p, {0.0, -5.0, 0.0});
  EXPECT_EQ(reps[0].bytes[12], 128);
  EXPECT_EQ(reps[1].bytes[2] | (reps[1].bytes[3] << 8), 10000);
  const HidReport start = encodePidEffectOperation(p, true);
  EXPECT_EQ(Bytes(start.bytes.begin(), start.bytes.begin() + 4), (Bytes{0x0a, 0x01, 0x01, 0xff}));
  const HidReport stop = encodePidEffectOperation(p, false);
  EXPECT_EQ(stop.bytes[2], 3);
}

TEST(DeviceProfiles, AllShippedProfilesLoadAndBadOnesAreRejected) {
  const auto all = loadDeviceProfiles(kDevices);
  EXPECT_GE(all.size(), 5u);
  for (const auto& p : all) {
    EXPECT_FALSE(p.name.empty());
    EXPECT_NE(p.vid, 0);
  }
  EXPECT_THROW(parseDeviceProfile("{", "x.json"), InputError);
  EXPECT_THROW(parseDeviceProfile(R"({"name":"a","vid":"zz","pid":"1"})", "x.json"), InputError);
  EXPECT_THROW(
      parseDeviceProfile(R"({"name":"a","vid":"1","pid":"1","input":{"layout":"odd"}})", "x.json"),
      InputError);
  EXPECT_THROW(
      parseDeviceProfile(R"({"name":"a","vid":"1","pid":"1","force":{"type":"axes","limit_n":-1}})",
                         "x.json"),
      InputError);
  try {
    parseDeviceProfile(R"({"name":"a","pid":"1"})", "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: missing 'vid'"), std::string::npos);
  }
  EXPECT_EQ(parseVidPid("256f:c635").first, 0x256f);
  EXPECT_EQ(parseVidPid("256f:c635").second, 0xc635);
  EXPECT_EQ(parseVidPid("0x046D:0xC626").first, 0x046d);
  EXPECT_THROW(parseVidPid("256f"), InputError);
  EXPECT_THROW(parseVidPid("12345:1"), InputError);
}

TEST(DeviceProfiles, IntegerFieldsMustBeIntegersInRange) {
  // A report id of 300 used to wrap to 44, 1.5 to truncate to 1, and 327.7 was undefined
  // behaviour (found by fuzz_device_profile). Each is now one line naming the field.
  const auto profileWith = [](const std::string& input, const std::string& force) {
    return R"({"name":"a","vid":"1","pid":"1","input":{)" + input + R"(},"force":{)" + force + "}}";
  };
  const std::string axes = R"("type":"axes","limit_n":3,"report_id":)";
  const struct {
    std::string json;
    std::string field;
  } bad[] = {
      {profileWith(R"("translation_report":300)", axes + "4"), "input.translation_report"},
      {profileWith(R"("rotation_report":1.5)", axes + "4"), "input.rotation_report"},
      {profileWith(R"("buttons_report":-1)", axes + "4"), "input.buttons_report"},
      {profileWith(R"("dof":"6")", axes + "4"), "input.dof"},
      {profileWith(R"("axis_map":[0,1,2.5])", axes + "4"), "input.axis_map"},
      {profileWith(R"("axis_map":[0,1])", axes + "4"), "input.axis_map"},
      {profileWith("", axes + "327.7"), "force.report_id"},
      {profileWith("", axes + R"(4,"report_size":1e30)"), "force.report_size"},
      {profileWith("", axes + R"(4,"axis_offsets":[1,3,-5])"), "force.axis_offsets"},
      {profileWith("", R"("type":"pid_constant_force","limit_n":3,"magnitude_max":40000)"),
       "force.magnitude_max"},
      {profileWith("", R"("type":"pid_constant_force","limit_n":3,"effect_block_index":256)"),
       "force.effect_block_index"},
  };
  for (const auto& b : bad) {
    try {
      (void)parseDeviceProfile(b.json, "p.json");
      ADD_FAILURE() << "accepted " << b.json;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("p.json: " + b.field, 0), 0u) << m;
    }
  }
  // The same fields with good values load, with the values given.
  const auto ok = parseDeviceProfile(
      profileWith(R"("translation_report":255,"rotation_report":0,"dof":3,"axis_map":[2,0,1])",
                  axes + R"(7,"report_size":16,"axis_offsets":[1,5,14])"),
      "p.json");
  EXPECT_EQ(ok.translationReport, 255);
  EXPECT_EQ(ok.rotationReport, 0);
  EXPECT_EQ(ok.dof, 3);
  EXPECT_EQ(ok.axisMap, (std::array<int, 3>{2, 0, 1}));
  EXPECT_EQ(ok.forceReport, 7);
  EXPECT_EQ(ok.forceReportSize, 16u);
  EXPECT_EQ(ok.forceAxisOffset, (std::array<int, 3>{1, 5, 14}));
}

TEST(HidDevice, HotPlugReportsForceAndUnplugDrivenStepByStep) {
  FakeHidTransport::Shared shared;
  shared.plugged = false;
  const DeviceProfile prof = profileNamed("generic-3dof-force.json");
  HidDevice::Options opt;
  opt.home = {0, 0, 10};
  opt.hotplugPollS = 0.5;
  HidDevice dev(
      std::make_unique<FakeHidTransport>(shared, HidDeviceInfo{prof.vid, prof.pid, "/dev/f", "f"}),
      {profileNamed("3dconnexion-spacenavigator.json"), prof}, opt);
  DeviceSample s;
  dev.ioStep(0.0);
  EXPECT_FALSE(dev.connected());
  EXPECT_FALSE(dev.poll(0.0, s));
  EXPECT_DOUBLE_EQ(dev.forceLimitN(), 0.0);  // the SpaceNavigator (input only) could connect
  shared.plugged = true;
  shared.refuseOpen = true;  // found but not openable (permissions)
  dev.ioStep(0.55);
  EXPECT_FALSE(dev.connected());
  EXPECT_EQ(dev.openFailures(), 1u);
  shared.refuseOpen = false;
  dev.ioStep(0.8);  // before the next enumeration: still nothing
  EXPECT_FALSE(dev.connected());
  dev.ioStep(1.1);
  ASSERT_TRUE(dev.connected());
  EXPECT_EQ(dev.enumerations(), 3u);
  EXPECT_DOUBLE_EQ(dev.forceLimitN(), 3.3);
  // Position mode: full scale 32767 -> 40 mm.
  shared.reports.push_back(Bytes{0x01, 0xff, 0x3f, 0x00, 0x00, 0x00, 0xc0, 0, 0, 0, 0, 0, 0});
  shared.reports.push_back(Bytes{0x03, 0x01});
  dev.ioStep(1.7);
  EXPECT_EQ(dev.reportsParsed(), 2u);
  ASSERT_TRUE(dev.poll(1.7, s));
  EXPECT_NEAR(s.position[0], 40.0 * 16383.0 / 32767.0, 1e-9);
  EXPECT_NEAR(s.position[2], 10.0 - 40.0 * 16384.0 / 32767.0, 1e-9);
  EXPECT_EQ(s.buttons, 1u);
  dev.sendForce(1.7, {1.0, 0.0, 0.0});
  dev.ioStep(1.71);
  ASSERT_FALSE(shared.written.empty());
  EXPECT_EQ(shared.written.back(), (Bytes{0x02, 0xe8, 0x03, 0, 0, 0, 0}));
  // Unplug: the device is lost, poll fails, and it is found again after re-plugging.
  shared.plugged = false;
  dev.ioStep(1.8);
  EXPECT_FALSE(dev.connected());
  EXPECT_EQ(dev.lostEvents(), 1u);
  EXPECT_FALSE(dev.poll(1.8, s));
  shared.plugged = true;
  dev.ioStep(2.4);
  EXPECT_TRUE(dev.connected());
  EXPECT_EQ(shared.opens, 2);
  ASSERT_TRUE(dev.poll(2.4, s));
  EXPECT_NEAR(s.position[2], 10.0, 1e-12);  // fresh connection starts at home
}

TEST(HidDevice, IoThreadWithPidDeviceStartsTheEffect) {
  FakeHidTransport::Shared shared;
  const DeviceProfile prof = profileNamed("generic-hid-pid-constant-force.json");
  HidDevice::Options opt;
  opt.vidPid = std::make_pair(prof.vid, prof.pid);
  HidDevice dev(
      std::make_unique<FakeHidTransport>(shared, HidDeviceInfo{prof.vid, prof.pid, "/dev/p", "p"}),
      {prof}, opt);
  dev.ioStep(0.0);
  ASSERT_TRUE(dev.connected());
  dev.sendForce(0.0, {0.0, 0.5, 0.0});
  dev.ioStep(0.01);
  ASSERT_EQ(shared.written.size(), 3u);  // set effect, constant force, start
  EXPECT_EQ(shared.written[0][0], 0x01);
  EXPECT_EQ(shared.written[1][0], 0x05);
  EXPECT_EQ(shared.written[2], (Bytes{0x0a, 0x01, 0x01, 0xff}));
  dev.ioStep(0.02);  // no new force: nothing written
  EXPECT_EQ(shared.written.size(), 3u);
}

// ---- 6-DoF: the device's rotation tilts the shaft -------------------------------------------

// Oracle: v rotated by angle about unit k through quaternions, q v q* (independent of Rodrigues).
Vec3 quaternionRotate(const Vec3& v, const Vec3& k, double angle) {
  const double w = std::cos(angle / 2), s = std::sin(angle / 2);
  const double qx = k[0] * s, qy = k[1] * s, qz = k[2] * s;
  // t = q * (0, v)
  const double tw = -qx * v[0] - qy * v[1] - qz * v[2];
  const double tx = w * v[0] + qy * v[2] - qz * v[1];
  const double ty = w * v[1] + qz * v[0] - qx * v[2];
  const double tz = w * v[2] + qx * v[1] - qy * v[0];
  // t * q^-1, q^-1 = (w, -qx, -qy, -qz)
  return {-tw * qx + tx * w - ty * qz + tz * qy, -tw * qy + ty * w - tz * qx + tx * qz,
          -tw * qz + tz * w - tx * qy + ty * qx};
}

TEST(HidSixDof, RotateAxisMatchesAQuaternionOracle) {
  const std::vector<Vec3> axes{{0, 0, 1}, {0.6, 0, 0.8}, {-0.48, 0.6, 0.64}};
  const std::vector<Vec3> ks{{1, 0, 0}, {0, 1, 0}, {0.36, 0.48, 0.8}, {0, -0.6, 0.8}};
  for (const Vec3& a : axes)
    for (const Vec3& k : ks)
      for (double ang : {0.0, 0.1, 0.7, 1.5, 3.0}) {
        const Vec3 got = rotateAxis(a, {k[0] * ang, k[1] * ang, k[2] * ang});
        const Vec3 want = quaternionRotate(a, k, ang);
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(got[d], want[d], 1e-12) << ang;
      }
  // No rotation leaves the axis alone; a zero axis is not normalised into NaN.
  const Vec3 z = rotateAxis({0, 0, 0}, {0.3, 0, 0});
  EXPECT_TRUE(std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2]));
}

TEST(HidSixDof, RotationDeflectionFollowsTheAxisMapAndHandedness) {
  DeviceProfile p = profileNamed("3dconnexion-spacenavigator.json");  // signs 1,-1,-1: det +1
  EXPECT_EQ(p.dof, 6);
  SixDofState s;
  s.rotation = {175, 350, -35};
  Vec3 r = rotationDeflection(s, p);
  EXPECT_NEAR(r[0], 0.5, 1e-12);
  EXPECT_NEAR(r[1], -1.0, 1e-12);
  EXPECT_NEAR(r[2], 0.1, 1e-12);
  // A mirroring map (one sign flipped): the pseudo-vector turns the other way.
  p.axisSign = {1, 1, -1};
  r = rotationDeflection(s, p);
  EXPECT_NEAR(r[0], -0.5, 1e-12);
  EXPECT_NEAR(r[1], -1.0, 1e-12);
  EXPECT_NEAR(r[2], -0.1, 1e-12);
  // A swap of two axes is a mirror too.
  p.axisSign = {1, 1, 1};
  p.axisMap = {1, 0, 2};
  r = rotationDeflection(s, p);
  EXPECT_NEAR(r[0], -1.0, 1e-12);
  EXPECT_NEAR(r[1], -0.5, 1e-12);
  EXPECT_NEAR(r[2], 0.1, 1e-12);
  // Dead band; dof 3 ignores rotation.
  s.rotation = {5, 0, 0};
  EXPECT_EQ(rotationDeflection(s, p)[1], 0.0);
  EXPECT_EQ(profileNamed("generic-3dof-force.json").dof, 3);
  p.dof = 3;
  s.rotation = {350, 350, 350};
  r = rotationDeflection(s, p);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 0.0);
  EXPECT_EQ(r[2], 0.0);
  // The profile reader is strict about the new fields.
  EXPECT_THROW(parseDeviceProfile(R"({"name":"x","vid":"1","pid":"2","input":{"dof":5}})", "x"),
               InputError);
  EXPECT_THROW(parseDeviceProfile(
                   R"({"name":"x","vid":"1","pid":"2","input":{"rotation_range_deg":-1}})", "x"),
               InputError);
}

Bytes singleReport(std::array<std::int16_t, 6> v) {
  Bytes b{0x01};
  for (std::int16_t x : v) {
    const auto u = static_cast<std::uint16_t>(x);
    b.push_back(static_cast<std::uint8_t>(u & 0xFF));
    b.push_back(static_cast<std::uint8_t>(u >> 8));
  }
  return b;
}

TEST(HidSixDof, PositionModeRotationTiltsTheShaftAboutTheBurr) {
  FakeHidTransport::Shared shared;
  DeviceProfile prof = profileNamed("generic-3dof-force.json");
  prof.dof = 6;
  prof.rotationRangeDeg = 30.0;
  HidDevice::Options opt;
  opt.home = {1, 2, 3};
  HidDevice dev(
      std::make_unique<FakeHidTransport>(shared, HidDeviceInfo{prof.vid, prof.pid, "/dev/f", "f"}),
      {prof}, opt);
  dev.ioStep(0.0);
  ASSERT_TRUE(dev.connected());
  // Full rotation about device x (= mesh x, identity map): +z tilts by 30 deg towards -y.
  shared.reports.push_back(singleReport({0, 0, 0, 32767, 0, 0}));
  dev.ioStep(0.01);
  DeviceSample s;
  ASSERT_TRUE(dev.poll(0.01, s));
  const double a = 30.0 * std::acos(-1.0) / 180.0;
  EXPECT_NEAR(s.axis[0], 0.0, 1e-12);
  EXPECT_NEAR(s.axis[1], -std::sin(a), 1e-9);
  EXPECT_NEAR(s.axis[2], std::cos(a), 1e-9);
  EXPECT_NEAR(s.position[0], 1.0, 1e-12);  // the burr centre stays: the pivot is the burr
  EXPECT_NEAR(s.position[2], 3.0, 1e-12);
  // Half a deflection about z and back to zero: position mode is absolute, no drift.
  shared.reports.push_back(singleReport({0, 0, 0, 0, 0, 0}));
  dev.ioStep(0.02);
  ASSERT_TRUE(dev.poll(0.02, s));
  EXPECT_NEAR(s.axis[2], 1.0, 1e-12);
  // The same reports with a dof-3 profile keep the fixed axis.
  FakeHidTransport::Shared shared3;
  prof.dof = 3;
  opt.axis = {0, 0.6, 0.8};
  HidDevice dev3(
      std::make_unique<FakeHidTransport>(shared3, HidDeviceInfo{prof.vid, prof.pid, "/dev/f", "f"}),
      {prof}, opt);
  dev3.ioStep(0.0);
  shared3.reports.push_back(singleReport({0, 0, 0, 32767, 32767, 0}));
  dev3.ioStep(0.01);
  ASSERT_TRUE(dev3.poll(0.01, s));
  EXPECT_DOUBLE_EQ(s.axis[1], 0.6);
  EXPECT_DOUBLE_EQ(s.axis[2], 0.8);
}

TEST(HidSixDof, RateModeIntegratesTheAngularVelocityWithoutAllocating) {
  FakeHidTransport::Shared shared;
  const DeviceProfile prof = profileNamed("3dconnexion-spacenavigator.json");
  HidDevice dev(
      std::make_unique<FakeHidTransport>(shared, HidDeviceInfo{prof.vid, prof.pid, "/dev/s", "s"}),
      {prof}, HidDevice::Options{});
  dev.ioStep(0.0);
  ASSERT_TRUE(dev.connected());
  DeviceSample s;
  ASSERT_TRUE(dev.poll(0.0, s));
  // Raw ry = +350 (full twist about the device's y): mesh rotation about -y (axis sign -1).
  shared.reports.push_back(Bytes{0x02, 0x00, 0x00, 0x5e, 0x01, 0x00, 0x00});
  dev.ioStep(0.001);
  const std::uint64_t before = testing::threadAllocations();
  for (int i = 1; i <= 500; ++i) ASSERT_TRUE(dev.poll(0.001 * i, s));  // 0.5 s at 1 kHz
  EXPECT_EQ(testing::threadAllocations(), before) << "poll() allocated";
  const double ang = prof.rotationRateDegPerS * std::acos(-1.0) / 180.0 * 0.5;
  const Vec3 want = quaternionRotate({0, 0, 1}, {0, -1, 0}, ang);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(s.axis[d], want[d], 1e-9);
  EXPECT_LT(s.axis[0], -0.4);  // tilted towards -x by 30 deg
  EXPECT_NEAR(std::sqrt(s.axis[0] * s.axis[0] + s.axis[1] * s.axis[1] + s.axis[2] * s.axis[2]), 1.0,
              1e-12);
}

TEST(HidapiTransport, EnumerationWithoutDevicesDoesNotCrash) {
  std::unique_ptr<HidTransport> t;
  try {
    t = makeHidapiTransport();
  } catch (const ProcessingError& e) {
    GTEST_SKIP() << e.what();
  }
  const auto list = t->enumerate();
  for (const auto& d : list) EXPECT_FALSE(d.path.empty());
  // A HID device over hidapi finds nothing here and reports no data, without crashing.
  HidDevice dev(std::move(t), loadDeviceProfiles(kDevices), HidDevice::Options{});
  dev.start();
  DeviceSample s;
  for (int i = 0; i < 20; ++i) dev.poll(0.001 * i, s);
  dev.stop();
  SUCCEED();
}

}  // namespace
}  // namespace tetdrill::haptics
