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

std::string shaftColumnsProblem(int nDirection, int nRotation) {
  if (nDirection != 0 && nDirection != 3) return "columns dx,dy,dz must come together";
  if (nRotation != 0 && nRotation != 4) return "columns qw,qx,qy,qz must come together";
  if (nDirection == 3 && nRotation == 4)
    return "give the shaft either as dx,dy,dz or as qw,qx,qy,qz, not both";
  return {};
}

Vec3 shaftAxisOfRotation(double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 0.0) || !std::isfinite(n)) return {0.0, 0.0, 1.0};
  w /= n, x /= n, y /= n, z /= n;
  // Third column of the rotation matrix: R * (0, 0, 1).
  return {2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)};
}

Vec3 unitShaftDirection(const Vec3& d, std::string& problem) {
  problem.clear();
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(n > 1e-9)) {
    problem = "direction dx,dy,dz is zero";
    return {0.0, 0.0, 1.0};
  }
  return {d[0] / n, d[1] / n, d[2] / n};
}

Vec3 shaftAxisOfUnitQuaternion(double w, double x, double y, double z, std::string& problem) {
  problem.clear();
  const double qn = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(std::abs(qn - 1.0) <= 1e-3)) {
    problem = "qw,qx,qy,qz is not a unit quaternion (length " + std::to_string(qn) + ")";
    return {0.0, 0.0, 1.0};
  }
  return unitShaftDirection(shaftAxisOfRotation(w, x, y, z), problem);  // to the last bit
}

std::vector<ToolPlacement> readToolPathCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot open");
  std::size_t lineNo = 0;
  auto fail = [&](const std::string& msg) {
    throw InputError(file + ":" + std::to_string(lineNo) + ": " + msg);
  };
  constexpr int kCols = 12;
  // t, x, y, z, radius, then the optional shaft: dx, dy, dz or qw, qx, qy, qz.
  int col[kCols] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  const char* names[kCols] = {"t",  "x",  "y",  "z",  "radius", "dx",
                              "dy", "dz", "qw", "qx", "qy",     "qz"};
  bool haveHeader = false;
  std::size_t headerCols = 0;
  std::vector<ToolPlacement> path;
  csv::Row row;
  while (csv::nextRow(in, lineNo, row, /*skipComments=*/false)) {
    const auto& cells = row.cells;
    if (!haveHeader) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string name = toLower(cells[i]);
        for (int k = 0; k < kCols; ++k) {
          if (name == names[k]) {
            if (col[k] >= 0) fail("duplicate column '" + name + "'");
            col[k] = static_cast<int>(i);
          }
        }
      }
      for (int k = 0; k < 4; ++k) {
        if (col[k] < 0) fail(std::string("missing column '") + names[k] + "' in header");
      }
      const int nDirection = (col[5] >= 0) + (col[6] >= 0) + (col[7] >= 0);
      const int nRotation = (col[8] >= 0) + (col[9] >= 0) + (col[10] >= 0) + (col[11] >= 0);
      const std::string bad = shaftColumnsProblem(nDirection, nRotation);
      if (!bad.empty()) fail(bad);
      haveHeader = true;
      headerCols = cells.size();
      continue;
    }
    if (cells.size() < headerCols) {
      fail("expected " + std::to_string(headerCols) + " columns, got " +
           std::to_string(cells.size()));
    }
    double v[kCols] = {0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0};
    for (int k = 0; k < kCols; ++k) {
      if (col[k] < 0) continue;
      const std::string& c = cells[static_cast<std::size_t>(col[k])];
      if (c.empty()) fail(std::string(names[k]) + " is empty");
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0')
        fail(std::string(names[k]) + " is not a number: '" + c + "'");
      if (!std::isfinite(x)) fail(std::string(names[k]) + " is not finite");
      // Coordinates (and radii) beyond 10 m are garbage, not a bone: refuse, naming the column.
      if (k > 0 && k < 5 && std::abs(x) > 1e4) {
        fail("column " + std::to_string(col[k] + 1) + " (" + names[k] + ") is " + c +
             " mm, beyond the 10 m range");
      }
      v[k] = x;
    }
    if (col[4] >= 0 && v[4] < 0) fail("radius is negative");
    if (!path.empty() && v[0] < path.back().t) fail("time goes backwards");
    ToolPlacement p{v[0], {v[1], v[2], v[3]}, v[4]};
    std::string bad;
    if (col[8] >= 0) {
      p.axis = shaftAxisOfUnitQuaternion(v[8], v[9], v[10], v[11], bad);
      p.hasAxis = true;
    } else if (col[5] >= 0) {
      p.axis = unitShaftDirection({v[5], v[6], v[7]}, bad);
      p.hasAxis = true;
    }
    if (!bad.empty()) fail(bad);
    path.push_back(p);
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

std::vector<Vec3> sweepCapsuleAxes(const std::vector<ToolPlacement>& path, double maxSegmentMm) {
  std::vector<Vec3> out;
  if (std::none_of(path.begin(), path.end(), [](const ToolPlacement& p) { return p.hasAxis; }))
    return out;
  if (path.size() == 1) return {path[0].axis};
  for (std::size_t i = 1; i < path.size(); ++i) {
    // The same segment count as sweepCapsules.
    const double len = dist(path[i].center, path[i - 1].center);
    std::size_t n = 1;
    if (maxSegmentMm > 0 && len > maxSegmentMm) {
      n = static_cast<std::size_t>(std::ceil(len / maxSegmentMm));
    }
    const Vec3& a = path[i - 1].axis;
    const Vec3& b = path[i].axis;
    for (std::size_t k = 0; k < n; ++k) {
      const double f = static_cast<double>(k + 1) / static_cast<double>(n);
      const Vec3 m{a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
      const double l = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      out.push_back(k + 1 == n || !(l > 1e-9) ? b : Vec3{m[0] / l, m[1] / l, m[2] / l});
    }
  }
  return out;
}

}  // namespace tetdrill::core
