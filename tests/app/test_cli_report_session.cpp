// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill report SESSION.tdsession`: a GUI session file (drilled mesh and the capsules that cut
// it, no times or forces) gives a report whose path length and removed volume are those of the
// session, which marks time and force unavailable, and whose pictures (EGL, no display) exist.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/session.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ReportCommand, SessionFileReportsWhatItHoldsAndSaysWhatIsMissing) {
  const fs::path dir = fs::path(TETDRILL_TEST_OUTPUT) / "report_session";
  fs::remove_all(dir);
  fs::create_directories(dir);
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  core::HierarchicalMesh mesh(std::move(m), core::ErosionParams{4});
  // Two cuts: 3 mm straight down, then 4 mm across (path length 7 mm by hand).
  const core::Capsule cuts[] = {{{0.5, 0.2, 6.0}, {0.5, 0.2, 3.0}, 1.5},
                                {{0.5, 0.2, 3.0}, {4.5, 0.2, 3.0}, 1.5}};
  double removed = 0.0;
  for (const auto& c : cuts) removed += mesh.erode(c).removedVolumeMm3;
  render::SessionSettings settings;
  settings.source = "cube12";
  render::saveSession(dir / "s.tdsession", mesh, settings, cuts);
  const fs::path html = dir / "s.html", json = dir / "s.json";
  const std::string cmd = std::string(TETDRILL_CLI_EXE) + " report " +
                          (dir / "s.tdsession").string() + " --out " + html.string() + " --json " +
                          json.string() + " 2> " + (dir / "err.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << readAll(dir / "err.txt");
  const auto j = nlohmann::json::parse(readAll(json));
  EXPECT_EQ(j["input_kind"], "session");
  EXPECT_FALSE(j["available"]["times"].get<bool>());
  EXPECT_TRUE(j["duration_s"].is_null());
  EXPECT_TRUE(j["force"].is_null());
  EXPECT_EQ(j["steps"].get<int>(), 2);
  EXPECT_NEAR(j["path_length_mm"].get<double>(), 7.0, 1e-12);
  EXPECT_NEAR(j["removed_volume_mm3"].get<double>(), removed, 1e-9);
  EXPECT_NEAR(j["removed_by_label"][0]["removed_mm3"].get<double>(), removed, 1e-9);
  const std::string page = readAll(html);
  EXPECT_NE(page.find("no times, forces"), std::string::npos);
  std::size_t pictures = 0;
  for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
       at = page.find("data:image/png;base64,", at + 1)) {
    ++pictures;
  }
  EXPECT_EQ(pictures, 2u);
}

}  // namespace
}  // namespace tetdrill
