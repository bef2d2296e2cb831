// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool path CSV and the capsules swept between placements (issue 3: a fast tool never skips
// material).
#include "tetdrill/core/tool_path.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "tetdrill/core/csv.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

std::vector<ToolPlacement> readToolPathCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open");
  std::size_t lineNo = 0;
  auto fail = [&](const std::string& msg) {
    throw InputError(file + ":" + std::to_string(lineNo) + ": " + msg);
  };
  int col[5] = {-1, -1, -1, -1, -1};  // t, x, y, z, radius
  const char* names[5] = {"t", "x", "y", "z", "radius"};
  bool haveHeader = false;
  std::size_t headerCols = 0;
  std::vector<ToolPlacement> path;
  csv::Row row;
  while (csv::nextRow(in, lineNo, row, /*skipComments=*/false)) {
    const auto& cells = row.cells;
    if (!haveHeader) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string name = toLower(cells[i]);
        for (int k = 0; k < 5; ++k) {
          if (name == names[k]) {
            if (col[k] >= 0) fail("duplicate column '" + name + "'");
            col[k] = static_cast<int>(i);
          }
        }
      }
      for (int k = 0; k < 4; ++k) {
        if (col[k] < 0) fail(std::string("missing column '") + names[k] + "' in header");
      }
      haveHeader = true;
      headerCols = cells.size();
      continue;
    }
    if (cells.size() < headerCols) {
      fail("expected " + std::to_string(headerCols) + " columns, got " +
           std::to_string(cells.size()));
    }
    double v[5] = {0, 0, 0, 0, 0};
    for (int k = 0; k < 5; ++k) {
      if (col[k] < 0) continue;
      const std::string& c = cells[static_cast<std::size_t>(col[k])];
      if (c.empty()) fail(std::string(names[k]) + " is empty");
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0')
        fail(std::string(names[k]) + " is not a number: '" + c + "'");
      if (!std::isfinite(x)) fail(std::string(names[k]) + " is not finite");
      v[k] = x;
    }
    if (col[4] >= 0 && v[4] < 0) fail("radius is negative");
    if (!path.empty() && v[0] < path.back().t) fail("time goes backwards");
    path.push_back({v[0], {v[1], v[2], v[3]}, v[4]});
  }
  if (!haveHeader) throw InputError(file + ": empty file (expected header t,x,y,z)");
  if (path.empty()) throw InputError(file + ": empty path (no placements)");
  return path;
}

std::vector<Capsule> sweepCapsules(const std::vector<ToolPlacement>& path, double defaultRadius,
                                   double maxSegmentMm) {
  std::vector<Capsule> out;
  auto radiusOf = [&](const ToolPlacement& p) { return p.radius > 0 ? p.radius : defaultRadius; };
  if (path.empty()) return out;
  if (path.size() == 1) {
    out.push_back({path[0].center, path[0].center, radiusOf(path[0])});
    return out;
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3& a = path[i - 1].center;
    const Vec3& b = path[i].center;
    // A capsule with a changing radius is approximated by the larger radius.
    const double r = std::max(radiusOf(path[i - 1]), radiusOf(path[i]));
    const double len = dist(b, a);
    std::size_t n = 1;
    if (maxSegmentMm > 0 && len > maxSegmentMm) {
      n = static_cast<std::size_t>(std::ceil(len / maxSegmentMm));
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double t0 = static_cast<double>(k) / static_cast<double>(n);
      const double t1 = static_cast<double>(k + 1) / static_cast<double>(n);
      Capsule c;
      for (int j = 0; j < 3; ++j) {
        c.a[j] = k == 0 ? a[j] : a[j] + t0 * (b[j] - a[j]);
        c.b[j] = k + 1 == n ? b[j] : a[j] + t1 * (b[j] - a[j]);
      }
      c.radius = r;
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace tetdrill::core
