// SPDX-License-Identifier: AGPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tool_path.h"

namespace tetdrill::core {
namespace {

std::string writeCsv(const std::string& name, const std::string& text) {
  const std::string path = std::string(TETDRILL_TEST_OUTPUT) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ToolPath, ReadsColumnsInAnyOrderWithBlankLines) {
  const auto f =
      writeCsv("ok.csv", "x, t ,z,y,radius,extra\n\n1,0,3,2,0.5,foo\n\n4,0.5,6,5,0,bar\n");
  const auto p = readToolPathCsv(f);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].t, 0.0);
  EXPECT_DOUBLE_EQ(p[0].center[0], 1.0);
  EXPECT_DOUBLE_EQ(p[0].center[1], 2.0);
  EXPECT_DOUBLE_EQ(p[0].center[2], 3.0);
  EXPECT_DOUBLE_EQ(p[0].radius, 0.5);
  EXPECT_DOUBLE_EQ(p[1].t, 0.5);
  EXPECT_DOUBLE_EQ(p[1].radius, 0.0);
}

TEST(ToolPath, RadiusColumnIsOptional) {
  const auto p = readToolPathCsv(writeCsv("norad.csv", "t,x,y,z\r\n0,1,2,3\r\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(p[0].radius, 0.0);
}

void expectError(const std::string& name, const std::string& text, const std::string& where,
                 const std::string& what) {
  const auto f = writeCsv(name, text);
  try {
    readToolPathCsv(f);
    FAIL() << "accepted " << name;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(f + where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(ToolPath, Errors) {
  expectError("missing.csv", "t,x,y\n0,1,2\n", ":1:", "missing column 'z'");
  expectError("nan.csv", "t,x,y,z\n0,1,2,3\n1,nan,2,3\n", ":3:", "not finite");
  expectError("word.csv", "t,x,y,z\n0,1,abc,3\n", ":2:", "y is not a number");
  expectError("short.csv", "t,x,y,z\n0,1,2\n", ":2:", "columns");
  expectError("back.csv", "t,x,y,z\n1,0,0,0\n0.5,0,0,0\n", ":3:", "backwards");
  expectError("negr.csv", "t,x,y,z,radius\n0,0,0,0,-1\n", ":2:", "negative");
  expectError("empty.csv", "t,x,y,z\n\n", "", "empty path");
  expectError("nothing.csv", "", "", "empty file");
  EXPECT_THROW(readToolPathCsv(std::string(TETDRILL_TEST_OUTPUT) + "/does-not-exist.csv"),
               InputError);
}

TEST(ToolPath, SweepSplitsLongSegments) {
  std::vector<ToolPlacement> path = {{0, {0, 0, 0}, 0}, {1, {10, 0, 0}, 0}, {2, {10, 0, 0.5}, 2.0}};
  const auto caps = sweepCapsules(path, 1.0, 3.0);
  ASSERT_EQ(caps.size(), 5u);  // 10 mm -> 4 pieces of 2.5 mm, then 0.5 mm
  double total = 0;
  for (std::size_t i = 0; i < caps.size(); ++i) {
    const auto& c = caps[i];
    const double len = std::hypot(c.b[0] - c.a[0], c.b[1] - c.a[1], c.b[2] - c.a[2]);
    EXPECT_LE(len, 3.0 + 1e-12);
    total += len;
    if (i > 0) {
      EXPECT_EQ(caps[i - 1].b, c.a);  // continuous
    }
  }
  EXPECT_NEAR(total, 10.5, 1e-12);
  EXPECT_DOUBLE_EQ(caps[0].radius, 1.0);
  EXPECT_DOUBLE_EQ(caps[4].radius, 2.0);
  EXPECT_EQ(caps.back().b, (Vec3{10, 0, 0.5}));

  const auto one = sweepCapsules({{0, {1, 2, 3}, 0}}, 1.5, 1.0);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].a, one[0].b);
  EXPECT_DOUBLE_EQ(one[0].radius, 1.5);
}

}  // namespace
}  // namespace tetdrill::core
