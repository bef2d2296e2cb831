// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/csv.h"

namespace tetdrill::core::csv {

namespace {
constexpr std::string_view kBlank = " \t\r\n";
}  // namespace

std::string trim(std::string_view text) {
  const auto b = text.find_first_not_of(kBlank);
  if (b == std::string_view::npos) return {};
  const auto e = text.find_last_not_of(kBlank);
  return std::string(text.substr(b, e - b + 1));
}

std::vector<std::string> splitLine(std::string_view line) {
  std::vector<std::string> out;
  if (line.empty()) return out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return out;
    }
    out.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

bool nextRow(std::istream& in, std::size_t& lineNo, Row& row, bool skipComments) {
  std::string line;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string t = trim(line);
    if (t.empty() || (skipComments && t[0] == '#')) continue;
    row.lineNo = lineNo;
    row.cells = splitLine(t);
    return true;
  }
  return false;
}

}  // namespace tetdrill::core::csv
