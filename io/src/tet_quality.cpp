// SPDX-License-Identifier: AGPL-3.0-or-later
// Shape measures of a tet mesh: dihedral-angle histogram and radius-edge ratio (plain geometry).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "small_linalg.h"
#include "tetdrill/io/bone_mesher.h"

namespace tetdrill::io {
namespace {

std::array<linalg::Vec3d, 4> corners(const core::TetMesh& mesh,
                                     const std::array<std::uint32_t, 4>& tet) {
  std::array<linalg::Vec3d, 4> p;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto v = mesh.point(tet[k]);
    p[k] = linalg::Vec3d(v[0], v[1], v[2]);
  }
  return p;
}

}  // namespace

std::vector<std::size_t> dihedralHistogram(const core::TetMesh& mesh, double binDeg) {
  const auto bins = static_cast<std::size_t>(std::ceil(180.0 / binDeg));
  std::vector<std::size_t> h(bins, 0);
  // The dihedral angle at edge (a, b) is the angle between the two faces through it, measured
  // inside the tet: the angle between the components of c - a and d - a orthogonal to b - a.
  constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  for (const auto& tet : mesh.tets) {
    const auto p = corners(mesh, tet);
    for (const auto& e : kEdges) {
      const linalg::Vec3d axis = (p[e[1]] - p[e[0]]).normalized();
      linalg::Vec3d u = p[e[2]] - p[e[0]], w = p[e[3]] - p[e[0]];
      u = u - axis * u.dot(axis);
      w = w - axis * w.dot(axis);
      const double nu = u.norm(), nw = w.norm();
      const double angle =
          nu > 0 && nw > 0
              ? std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * 180.0 / std::numbers::pi
              : 0.0;
      h[std::min(bins - 1, static_cast<std::size_t>(angle / binDeg))] += 1;
    }
  }
  return h;
}

double maxRadiusEdgeRatio(const core::TetMesh& mesh) {
  double worst = 0.0;
  for (const auto& tet : mesh.tets) {
    const auto p = corners(mesh, tet);
    const linalg::Vec3d a = p[1] - p[0], b = p[2] - p[0], c = p[3] - p[0];
    const double det = 2.0 * a.dot(b.cross(c));
    if (det == 0.0) return std::numeric_limits<double>::infinity();
    const linalg::Vec3d centre =
        (b.cross(c) * a.dot(a) + c.cross(a) * b.dot(b) + a.cross(b) * c.dot(c)) / det;
    double shortest = std::numeric_limits<double>::max();
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) shortest = std::min(shortest, (p[i] - p[j]).norm());
    }
    worst = std::max(worst, centre.norm() / shortest);
  }
  return worst;
}

}  // namespace tetdrill::io
