// SPDX-License-Identifier: AGPL-3.0-or-later
// The shared toolkit (issue 15): CSV splitting and trimming, atomic file output, percentiles and
// their keys, lower-case extensions. Expected values are written out by hand or computed by an
// independent brute-force definition.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/csv.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/percentile.h"

namespace tetdrill::core {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(TETDRILL_TEST_OUTPUT) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string readAll(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Csv, TrimRemovesSpacesTabsCrLfOnBothSidesOnly) {
  EXPECT_EQ(csv::trim(" \t a b \r\n"), "a b");
  EXPECT_EQ(csv::trim(" \t\r\n"), "");
  EXPECT_EQ(csv::trim(""), "");
  EXPECT_EQ(csv::trim("x"), "x");
}

TEST(Csv, SplitKeepsEmptyCellsAndATrailingOne) {
  EXPECT_EQ(csv::splitLine("a, b ,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(csv::splitLine("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(csv::splitLine("a,"), (std::vector<std::string>{"a", ""}));
  EXPECT_EQ(csv::splitLine(",a"), (std::vector<std::string>{"", "a"}));
  EXPECT_EQ(csv::splitLine(","), (std::vector<std::string>{"", ""}));
  EXPECT_EQ(csv::splitLine("\tt\r"), (std::vector<std::string>{"t"}));
  EXPECT_TRUE(csv::splitLine("").empty());
}

TEST(Csv, RowsSkipBlankLinesAndOptionallyCommentsAndCountEveryLine) {
  const std::string text = "t,x\r\n\n  \n# note\n1, 2\n";
  for (const bool comments : {false, true}) {
    std::istringstream in(text);
    std::size_t lineNo = 0;
    csv::Row row;
    std::vector<std::size_t> lines;
    std::vector<std::vector<std::string>> cells;
    while (csv::nextRow(in, lineNo, row, comments)) {
      lines.push_back(row.lineNo);
      cells.push_back(row.cells);
    }
    const std::vector<std::size_t> want =
        comments ? std::vector<std::size_t>{1, 5} : std::vector<std::size_t>{1, 4, 5};
    EXPECT_EQ(lines, want) << "skipComments " << comments;
    EXPECT_EQ(cells.front(), (std::vector<std::string>{"t", "x"}));
    EXPECT_EQ(cells.back(), (std::vector<std::string>{"1", "2"}));
    EXPECT_EQ(lineNo, 5u);
  }
}

TEST(AtomicFile, WritesTheFileAndLeavesNoTemporary) {
  const fs::path d = freshDir("atomic_ok");
  fs::path seenTemp;
  writeAtomically(d / "out.nii.gz", [&](const fs::path& temp) {
    seenTemp = temp;
    EXPECT_EQ(temp.parent_path(), d);
    // The full name is kept as the temporary's suffix: writers that pick by extension agree.
    const std::string n = temp.filename().string();
    EXPECT_EQ(n.rfind(".tetdrill-tmp-", 0), 0u) << n;
    EXPECT_TRUE(n.size() > 7 && n.compare(n.size() - 7, 7, ".nii.gz") == 0) << n;
    std::ofstream(temp, std::ios::binary) << "payload";
  });
  EXPECT_EQ(namesIn(d), (std::vector<std::string>{"out.nii.gz"}));
  EXPECT_EQ(readAll(d / "out.nii.gz"), "payload");
  EXPECT_FALSE(fs::exists(seenTemp));
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileAndRemovesTheTemporary) {
  const fs::path d = freshDir("atomic_fail");
  std::ofstream(d / "keep.txt") << "old";
  EXPECT_THROW(writeAtomically(d / "keep.txt",
                               [&](const fs::path& temp) {
                                 std::ofstream(temp) << "half";
                                 throw ProcessingError("writer failed");
                               }),
               ProcessingError);
  EXPECT_EQ(namesIn(d), (std::vector<std::string>{"keep.txt"}));
  EXPECT_EQ(readAll(d / "keep.txt"), "old");
}

TEST(AtomicFile, MissingFolderAndEmptyNameAreInputErrors) {
  const fs::path d = freshDir("atomic_nofolder");
  try {
    writeAtomically(d / "none" / "x.vtu", [](const fs::path&) { FAIL() << "must not write"; });
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StagedFile(fs::path{}), InputError);
}

TEST(AtomicFile, StagedFilesCommitTogetherOrNotAtAll) {
  const fs::path d = freshDir("atomic_staged");
  {
    StagedFile a(d / "a.json");
    StagedFile b(d / "b.json");
    EXPECT_NE(a.temp(), b.temp());
    std::ofstream(a.temp()) << "A";
    std::ofstream(b.temp()) << "B";
    // Not committed: both temporaries go when the objects do.
  }
  EXPECT_TRUE(namesIn(d).empty());
  {
    StagedFile a(d / "a.json");
    std::ofstream(a.temp()) << "A";
    StagedFile moved(std::move(a));
    moved.commit();
  }
  EXPECT_EQ(namesIn(d), (std::vector<std::string>{"a.json"}));
  // A rename onto a folder fails: the error is returned, the temporary removed.
  fs::create_directories(d / "dir.json" / "x");
  StagedFile c(d / "dir.json");
  std::ofstream(c.temp()) << "C";
  EXPECT_TRUE(static_cast<bool>(c.tryCommit()));
  EXPECT_EQ(namesIn(d), (std::vector<std::string>{"a.json", "dir.json"}));
  StagedFile e(d / "e.json");
  std::ofstream(e.temp()) << "E";
  e.discard();
  EXPECT_THROW(e.commit(), InputError);
  EXPECT_EQ(namesIn(d), (std::vector<std::string>{"a.json", "dir.json"}));
}

// Brute force: the smallest value v such that at least q * n values are <= v.
double nearestRankOracle(const std::vector<double>& v, double q) {
  double best = 0;
  bool found = false;
  for (double cand : v) {
    std::size_t atMost = 0;
    for (double x : v) atMost += x <= cand ? 1 : 0;
    if (static_cast<double>(atMost) >= q * static_cast<double>(v.size()) &&
        (!found || cand < best)) {
      best = cand;
      found = true;
    }
  }
  return best;
}

TEST(Percentile, MatchesTheNearestRankDefinition) {
  EXPECT_EQ(percentile({}, 0.5), 0.0);
  EXPECT_EQ(percentile({7.0}, 0.99), 7.0);
  EXPECT_EQ(percentile({4, 1, 3, 2}, 0.5), 2.0);
  EXPECT_EQ(percentile({4, 1, 3, 2}, 0.51), 3.0);
  EXPECT_EQ(percentile({4, 1, 3, 2}, 1.0), 4.0);
  EXPECT_EQ(percentile({4, 1, 3, 2}, 0.0), 1.0);
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> v(1 + trial % 37);
    for (double& x : v) x = u(rng);
    for (double q : {0.01, 0.25, 0.5, 0.9, 0.95, 0.99, 0.999}) {
      ASSERT_EQ(percentile(v, q), nearestRankOracle(v, q)) << "n " << v.size() << " q " << q;
    }
  }
}

TEST(Percentile, KeysHaveOneSpelling) {
  EXPECT_EQ(percentileKey(0.5), "p50");
  EXPECT_EQ(percentileKey(0.95), "p95");
  EXPECT_EQ(percentileKey(0.99), "p99");
  EXPECT_EQ(percentileKey(0.999), "p999");
}

TEST(FileNames, ExtensionsCompareInLowerCase) {
  EXPECT_EQ(lowerExtension("a/B.VTU"), ".vtu");
  EXPECT_EQ(lowerExtension("noext"), "");
  EXPECT_EQ(lowerExtension("x.Nii.GZ"), ".gz");
  EXPECT_TRUE(hasSuffix("dir.x/Scan.NII.gz", ".nii.gz"));
  EXPECT_FALSE(hasSuffix("dir.nii.gz/scan", ".nii.gz"));
  EXPECT_EQ(toLower("T,X,Radius"), "t,x,radius");
}

}  // namespace
}  // namespace tetdrill::core
