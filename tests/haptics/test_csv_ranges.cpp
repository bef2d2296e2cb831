// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool-path and device-script CSVs with absurd coordinates (issue 14): beyond 10 m, or 1e308, is
// refused with the file, the line and the column; 9.999 m (the control) is accepted.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/haptics/device.h"

namespace tetdrill {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string file = std::string(TETDRILL_TEST_OUTPUT) + "/" + name;
  std::ofstream(file) << text;
  return file;
}

template <typename F>
void expectRejected(F&& read, const std::string& fragment) {
  try {
    read();
    ADD_FAILURE() << "accepted; expected '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CsvRanges, ToolPathCoordinatesBeyondTenMetresAreRejectedWithLineAndColumn) {
  const auto ok = write("path_ok.csv", "t,x,y,z\n0,0,0,0\n1,9999,0,-9999\n");
  EXPECT_EQ(core::readToolPathCsv(ok).size(), 2u);
  const auto huge = write("path_huge.csv", "t,x,y,z\n0,0,0,0\n1,0,1e308,0\n");
  expectRejected([&] { (void)core::readToolPathCsv(huge); },
                 "path_huge.csv:3: column 3 (y) is 1e308 mm, beyond the 10 m range");
  const auto far = write("path_far.csv", "z,t,x,y\n-10000.5,0,0,0\n");
  expectRejected([&] { (void)core::readToolPathCsv(far); }, ":2: column 1 (z)");
}

TEST(CsvRanges, DeviceScriptCoordinatesBeyondTenMetresAreRejectedWithLineAndColumn) {
  const auto ok = write("dev_ok.csv", "t,x,y,z\n0,0,0,9999\n");
  EXPECT_EQ(haptics::readDeviceCsv(ok).size(), 1u);
  const auto huge = write("dev_huge.csv", "t,x,y,z\n0,0,0,0\n0.5,-1e308,0,0\n");
  expectRejected([&] { (void)haptics::readDeviceCsv(huge); },
                 "dev_huge.csv:3: column 2 (x) is -1e308 mm, beyond the 10 m range");
}

}  // namespace
}  // namespace tetdrill
