// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool paths with the shaft's axis: the optional dx,dy,dz or qw,qx,qy,qz columns, by the rules of
// device scripts (the same code, core/tool_path.h), and the axis per swept capsule.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <fstream>
#include <string>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tool_path.h"

namespace tetdrill::core {
namespace {

std::string writeCsv(const std::string& name, const std::string& text) {
  // Per process: ctest may run this executable's tests side by side.
  const std::string path =
      std::string(TETDRILL_TEST_OUTPUT) + "/axis-" + std::to_string(::getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

void expectUnit(const Vec3& v, const Vec3& want) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[k], want[k], 1e-12) << "component " << k;
}

TEST(ToolPathAxis, OldFilesHaveNoAxis) {
  const auto p = readToolPathCsv(writeCsv("old.csv", "t,x,y,z,radius\n0,1,2,3,1\n1,2,2,3,1\n"));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_FALSE(p[0].hasAxis);
  EXPECT_FALSE(p[1].hasAxis);
  EXPECT_TRUE(sweepCapsuleAxes(p, 0.5).empty());
}

TEST(ToolPathAxis, DirectionColumnsAreMadeUnit) {
  const auto p =
      readToolPathCsv(writeCsv("dir.csv", "t,x,y,z,DX,dy,dz\n0,0,0,0,0,0,2\n1,1,0,0,3,0,4\n"));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_TRUE(p[0].hasAxis);
  expectUnit(p[0].axis, {0, 0, 1});
  expectUnit(p[1].axis, {0.6, 0, 0.8});
}

TEST(ToolPathAxis, QuaternionColumnsTurnTheHomeAxis) {
  // 90 degrees about +y takes the home shaft +z onto +x; 90 about +x takes it onto -y.
  const double h = std::sqrt(0.5);
  const std::string text = "qw,qx,qy,qz,t,x,y,z\n1,0,0,0,0,0,0,0\n" + std::to_string(h) + ",0," +
                           std::to_string(h) + ",0,1,1,0,0\n" + std::to_string(h) + "," +
                           std::to_string(h) + ",0,0,2,2,0,0\n";
  const auto p = readToolPathCsv(writeCsv("quat.csv", text));
  ASSERT_EQ(p.size(), 3u);
  expectUnit(p[0].axis, {0, 0, 1});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[1].axis[k], (Vec3{1, 0, 0})[k], 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[2].axis[k], (Vec3{0, -1, 0})[k], 1e-6);
  EXPECT_TRUE(p[2].hasAxis);
  // The same formula as device scripts (haptics::shaftAxisOfRotation delegates to it).
  expectUnit(shaftAxisOfRotation(h, 0, h, 0), {1, 0, 0});
}

void expectError(const std::string& name, const std::string& text, const std::string& where,
                 const std::string& what) {
  const auto f = writeCsv(name, text);
  try {
    readToolPathCsv(f);
    FAIL() << "accepted " << name;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find(f + where + " " + what), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(ToolPathAxis, BadShaftsAreRefusedWithFileAndLine) {
  expectError("q3.csv", "t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n",
              ":1:", "columns qw,qx,qy,qz must come together");
  expectError("d2.csv", "t,x,y,z,dx,dy\n0,0,0,0,1,0\n",
              ":1:", "columns dx,dy,dz must come together");
  expectError("both.csv", "t,x,y,z,dx,dy,dz,qw,qx,qy,qz\n0,0,0,0,0,0,1,1,0,0,0\n",
              ":1:", "give the shaft either as dx,dy,dz or as qw,qx,qy,qz, not both");
  expectError("long.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,2,0,0,0\n",
              ":3:", "qw,qx,qy,qz is not a unit quaternion (length 2.000000)");
  expectError("near.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1.002,0,0,0\n",
              ":2:", "qw,qx,qy,qz is not a unit quaternion");
  expectError("zero.csv", "t,x,y,z,dx,dy,dz\n0,0,0,0,0,0,0\n", ":2:", "direction dx,dy,dz is zero");
  expectError("word.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,a,0,0\n",
              ":2:", "qx is not a number: 'a'");
  expectError("inf.csv", "t,x,y,z,dx,dy,dz\n0,0,0,0,inf,0,0\n", ":2:", "dx is not finite");
  expectError("dup.csv", "t,x,y,z,qw,qx,qy,qz,qw\n0,0,0,0,1,0,0,0,1\n",
              ":1:", "duplicate column 'qw'");
  // Within 1e-3 of unit length is accepted.
  EXPECT_EQ(
      readToolPathCsv(writeCsv("ok.csv", "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1.0009,0,0,0\n")).size(),
      1u);
}

TEST(ToolPathAxis, EachCapsuleGetsTheBlendedAxisOfItsEnd) {
  std::vector<ToolPlacement> path(2);
  path[0].center = {0, 0, 0};
  path[1].center = {4, 0, 0};
  path[1].t = 1;
  path[0].hasAxis = path[1].hasAxis = true;
  path[0].axis = {0, 0, 1};
  path[1].axis = {1, 0, 0};
  const auto caps = sweepCapsules(path, 1.0, 2.0);
  const auto axes = sweepCapsuleAxes(path, 2.0);
  ASSERT_EQ(caps.size(), 2u);
  ASSERT_EQ(axes.size(), caps.size());
  expectUnit(axes[0], {std::sqrt(0.5), 0, std::sqrt(0.5)});  // half way: 45 degrees
  expectUnit(axes[1], {1, 0, 0});
  path.resize(1);
  ASSERT_EQ(sweepCapsuleAxes(path, 2.0).size(), 1u);
  expectUnit(sweepCapsuleAxes(path, 2.0)[0], {0, 0, 1});
}

}  // namespace
}  // namespace tetdrill::core
