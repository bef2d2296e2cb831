// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill render`: exit codes, the PNG it writes, nothing written on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "image_compare.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill {
namespace {

int run(const std::string& args) {
  const std::string cmd = std::string(TETDRILL_CLI_EXE) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::filesystem::path out(const std::string& name) {
  auto p = std::filesystem::path(TETDRILL_TEST_OUTPUT) / name;
  std::filesystem::remove(p);
  return p;
}

TEST(RenderCommand, WritesPngOfRequestedSize) {
  if (!render::haveDisplay()) GTEST_SKIP() << "no X display (run under xvfb-run)";
  const auto png = out("cli_cube_front.png");
  ASSERT_EQ(run("render cube12 --camera front --size 320x240 --out " + png.string()), 0);
  const render::RgbImage img = render::readPng(png);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  // The cube fills the middle of the image: its centre pixel is bone coloured (bright, warm),
  // unlike the dark blue-grey background in the corner.
  const std::size_t mid = 3 * (static_cast<std::size_t>(120) * 320 + 160);
  EXPECT_GT(img.rgb[mid], 100);
  EXPECT_GT(img.rgb[mid], img.rgb[mid + 2]);
  EXPECT_LT(img.rgb[0], 60);
}

TEST(RenderCommand, BadInputExitsTwoAndWritesNothing) {
  const auto png = out("cli_bad.png");
  EXPECT_EQ(run("render cube12 --camera sideways --out " + png.string()), 2);
  EXPECT_EQ(run("render /nonexistent/mesh.vtu --out " + png.string()), 2);
  EXPECT_EQ(run("render cube12 --size 12by7 --out " + png.string()), 2);
  EXPECT_FALSE(std::filesystem::exists(png));
}

}  // namespace
}  // namespace tetdrill
