// SPDX-License-Identifier: AGPL-3.0-or-later
// Virtual, scripted and recording devices; malformed scripts give "FILE:LINE: problem".
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tetdrill/core/error.h"
#include "tetdrill/haptics/device.h"

namespace tetdrill::haptics {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = std::string(TETDRILL_TEST_OUTPUT) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::string& path) {
  try {
    ScriptedDevice d(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScriptedDevice, HeaderlessFourColumnsInterpolates) {
  const auto path = writeFile("four.csv", "0,0,0,10\n1,10,0,0\n2,10,0,0\n");
  ScriptedDevice d(path);
  EXPECT_DOUBLE_EQ(d.duration(), 2.0);
  DeviceSample s;
  ASSERT_TRUE(d.poll(0.25, s));
  EXPECT_NEAR(s.position[0], 2.5, 1e-12);
  EXPECT_NEAR(s.position[2], 7.5, 1e-12);
  EXPECT_EQ(s.buttons, kButtonSpin);  // no buttons column: the burr spins
  EXPECT_DOUBLE_EQ(s.axis[2], 1.0);
  ASSERT_TRUE(d.poll(1.5, s));
  EXPECT_NEAR(s.position[0], 10.0, 1e-12);
  EXPECT_FALSE(d.finished(2.0));
  EXPECT_TRUE(d.finished(2.01));
  ASSERT_TRUE(d.poll(5.0, s));  // holds the last row
  EXPECT_NEAR(s.position[0], 10.0, 1e-12);
}

TEST(ScriptedDevice, HeaderWithAnyColumnOrderDirectionAndButtons) {
  const auto path = writeFile("header.csv",
                              "# comment\nbuttons,t,x,y,z,dx,dy,dz,extra\n0,0,1,2,3,0,0,2,x\n"
                              "1,1,1,2,3,0,3,0,y\n");
  ScriptedDevice d(path);
  DeviceSample s;
  d.poll(0.0, s);
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_DOUBLE_EQ(s.axis[2], 1.0);  // normalised
  d.poll(1.0, s);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_DOUBLE_EQ(s.axis[1], 1.0);
}

TEST(ScriptedDevice, EightColumnsHeaderless) {
  ScriptedDevice d(writeFile("eight.csv", "0,1,2,3,1,0,0,0\n0.5,1,2,3,1,0,0,1\n"));
  DeviceSample s;
  d.poll(0.6, s);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_DOUBLE_EQ(s.axis[0], 1.0);
}

TEST(ScriptedDevice, MalformedFilesNameFileAndLine) {
  struct Case {
    const char* name;
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"bad_num.csv", "0,0,0,0\n1,abc,0,0\n", "bad_num.csv:2: x is not a number: 'abc'"},
      {"bad_cols.csv", "0,0,0,0\n1,0,0\n", "bad_cols.csv:2: 3 columns, expected 4"},
      {"six_cols.csv", "0,0,0,0,0,0\n", "bad"},
      {"backwards.csv", "t,x,y,z\n1,0,0,0\n0.5,0,0,0\n", "backwards.csv:3: time goes backwards"},
      {"no_z.csv", "t,x,y\n0,0,0\n", "no_z.csv:1: missing column 'z'"},
      {"nan.csv", "0,0,nan,0\n", "nan.csv:1: y is not"},
      {"zero_dir.csv", "0,0,0,0,0,0,0\n", "zero_dir.csv:1: direction dx,dy,dz is zero"},
      {"neg_buttons.csv", "0,0,0,0,-1\n", "neg_buttons.csv:1: buttons must be"},
      {"empty.csv", "t,x,y,z\n", "empty.csv: the device script has no samples"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(writeFile(c.name, c.text));
    if (std::string(c.name) == "six_cols.csv") {
      EXPECT_NE(msg.find("six_cols.csv:1: 6 columns"), std::string::npos) << msg;
    } else {
      EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    }
  }
  EXPECT_NE(errorOf("/nonexistent/dir/x.csv").find("cannot open"), std::string::npos);
}

// A 6-DoF trajectory: the handpiece's rotation as a quaternion per row (README "6-DoF handpiece
// and shaft contact"). The axis is R(q) * (0,0,1), checked against a rotation about x by hand.
TEST(ScriptedDevice, QuaternionColumnsTiltTheShaft) {
  const double a = 40.0 * std::acos(-1.0) / 180.0;  // 40 deg about +x
  const std::string row2 = "1,0,0,5," + std::to_string(std::cos(a / 2)) + "," +
                           std::to_string(std::sin(a / 2)) + ",0,0\n";
  ScriptedDevice d(writeFile("q_tilt.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,5,1,0,0,0\n" + row2));
  DeviceSample s;
  d.poll(0.0, s);
  EXPECT_DOUBLE_EQ(s.axis[2], 1.0);
  d.poll(1.0, s);
  EXPECT_NEAR(s.axis[0], 0.0, 1e-6);
  EXPECT_NEAR(s.axis[1], -std::sin(a), 1e-6);
  EXPECT_NEAR(s.axis[2], std::cos(a), 1e-6);
  // About y by 90 deg: +z goes to +x; about z: the shaft stays (a twist about itself).
  const double h = std::sqrt(0.5);
  Vec3 v = shaftAxisOfRotation(h, 0, h, 0);
  EXPECT_NEAR(v[0], 1.0, 1e-12);
  EXPECT_NEAR(v[2], 0.0, 1e-12);
  v = shaftAxisOfRotation(h, 0, 0, h);
  EXPECT_NEAR(v[2], 1.0, 1e-12);
  // Old files stay valid and the malformed new ones name file and line.
  struct Case {
    const char* name;
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"q_part.csv", "t,x,y,z,qw,qx\n0,0,0,0,1,0\n", "q_part.csv:1: columns qw,qx,qy,qz must"},
      {"q_both.csv", "t,x,y,z,dx,dy,dz,qw,qx,qy,qz\n0,0,0,0,0,0,1,1,0,0,0\n",
       "q_both.csv:1: give the shaft either"},
      {"q_norm.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,0.5,0.5,0,0\n",
       "q_norm.csv:3: qw,qx,qy,qz is not a unit quaternion"},
      {"q_nan.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,nan,0\n", "q_nan.csv:2: qy is not"},
      {"q_text.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,z\n", "q_text.csv:2: qz is not a number"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorOf(writeFile(c.name, c.text));
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
  }
}

TEST(VirtualDevice, PoseAndDisconnect) {
  VirtualDevice d(2.0);
  d.setPose({1, 2, 3}, {0, 1, 0}, 0);
  DeviceSample s;
  ASSERT_TRUE(d.poll(0.0, s));
  EXPECT_EQ(s.position[1], 2.0);
  EXPECT_EQ(s.buttons, 0u);
  d.setConnected(false);
  EXPECT_FALSE(d.poll(0.001, s));
  EXPECT_FALSE(d.poll(0.002, s));
  EXPECT_EQ(d.lostEvents(), 1u);
  d.setConnected(true);
  EXPECT_TRUE(d.poll(0.003, s));
  d.sendForce(0.003, {0.5, 0, 0});
  EXPECT_EQ(d.lastForce()[0], 0.5);
  EXPECT_DOUBLE_EQ(d.forceLimitN(), 2.0);
}

TEST(RecordingDevice, RecordsEverySampleAndTheRecordingReplays) {
  std::vector<DeviceSample> rows;
  for (int i = 0; i <= 4; ++i) {
    DeviceSample s;
    s.t = 0.1 * i;
    s.position = {1.0 * i, 0.5, -2.0};
    s.buttons = static_cast<std::uint32_t>(i % 2);
    rows.push_back(s);
  }
  const std::string out = std::string(TETDRILL_TEST_OUTPUT) + "/recorded.csv";
  std::filesystem::remove(out);
  {
    RecordingDevice rec(std::make_unique<ScriptedDevice>(rows), out);
    rec.start();
    DeviceSample s;
    for (int i = 0; i < 300; ++i) {
      const double t = 0.001 * i;
      ASSERT_TRUE(rec.poll(t, s));
      rec.sendForce(t, {0.0, 0.0, 0.01 * i});
    }
    EXPECT_FALSE(std::filesystem::exists(out));  // only renamed into place by stop()
    rec.stop();
    EXPECT_EQ(rec.written(), 300u);
    EXPECT_EQ(rec.dropped(), 0u);
  }
  ScriptedDevice replay(out);
  ASSERT_EQ(replay.rows().size(), 300u);
  DeviceSample s;
  replay.poll(0.25, s);
  EXPECT_NEAR(s.position[0], 2.5, 1e-5);
  EXPECT_EQ(s.buttons, 0u);  // row 2 (t=0.2..0.3) has buttons 0
  // The force column was written too.
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,z,dx,dy,dz,buttons,fx,fy,fz");
  std::getline(in, line);
  std::getline(in, line);
  EXPECT_NE(line.find(",0.010000"), std::string::npos) << line;
}

TEST(RecordingDevice, UnwritablePathIsAnInputError) {
  RecordingDevice rec(std::make_unique<VirtualDevice>(), "/nonexistent/dir/out.csv");
  EXPECT_THROW(rec.start(), InputError);
}

}  // namespace
}  // namespace tetdrill::haptics
