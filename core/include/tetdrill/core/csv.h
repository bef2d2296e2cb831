// SPDX-License-Identifier: AGPL-3.0-or-later
// The one CSV splitter of the project (tool paths in core, device scripts in haptics): a line is
// split at commas, and every cell (and every line) is trimmed of spaces, tabs, CR and LF. No
// quoting: TetDrill's CSV files hold numbers and column names only.
#pragma once
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace tetdrill::core::csv {

/// `text` without leading and trailing spaces, tabs, CR and LF (the one trimming rule).
[[nodiscard]] std::string trim(std::string_view text);

/// The cells of one line, split at every comma and trimmed; a trailing comma gives a last, empty
/// cell ("a,b," -> {"a", "b", ""}); an empty line gives no cell.
[[nodiscard]] std::vector<std::string> splitLine(std::string_view line);

/// One non-blank line of a CSV file: its 1-based line number and its trimmed cells.
struct Row {
  std::size_t lineNo = 0;
  std::vector<std::string> cells;
};

/// Reads the next non-blank line of `in` (lines that are blank after trimming are skipped, and so
/// are lines starting with '#' when skipComments is set). `lineNo` counts every line read so far.
/// Returns false at the end of the stream.
bool nextRow(std::istream& in, std::size_t& lineNo, Row& row, bool skipComments);

}  // namespace tetdrill::core::csv
