// SPDX-License-Identifier: AGPL-3.0-or-later
// peelBadRoots (ct_carve.h): ill-shaped root tets on the boundary that no bone can reach are
// dropped, layer after layer; the carve would erase them whole, so the carved bone is unchanged.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>
#include <vector>

#include "small_linalg.h"
#include "tet_subset.h"
#include "tetdrill/io/ct_carve.h"

namespace tetdrill::io {
namespace {

using linalg::Vec3d;
using Tet = std::array<Vec3d, 4>;

Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Circumradius / shortest edge (infinite for a flat tet).
double radiusEdge(const Tet& p) {
  const Vec3d a = p[1] - p[0], b = p[2] - p[0], c = p[3] - p[0];
  const double det = 2.0 * a.dot(cross(b, c));
  if (det == 0.0) return std::numeric_limits<double>::infinity();
  const Vec3d centre =
      (cross(b, c) * a.dot(a) + cross(c, a) * b.dot(b) + cross(a, b) * c.dot(c)) / det;
  double shortest = std::numeric_limits<double>::max();
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      const Vec3d e = p[i] - p[j];
      shortest = std::min(shortest, std::sqrt(e.dot(e)));
    }
  }
  return std::sqrt(centre.dot(centre)) / shortest;
}

// Smallest dihedral angle, degrees: the angle at edge (a, b) between the parts of c - a and
// d - a orthogonal to b - a.
double minDihedral(const Tet& p) {
  constexpr int kEdges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  double worst = 180.0;
  for (const auto& e : kEdges) {
    Vec3d axis = p[e[1]] - p[e[0]];
    const double len = std::sqrt(axis.dot(axis));
    if (len == 0.0) return 0.0;
    axis = axis / len;
    Vec3d u = p[e[2]] - p[e[0]], w = p[e[3]] - p[e[0]];
    u = u - axis * u.dot(axis);
    w = w - axis * w.dot(axis);
    const double nu = std::sqrt(u.dot(u)), nw = std::sqrt(w.dot(w));
    if (nu == 0.0 || nw == 0.0) return 0.0;
    worst = std::min(
        worst, std::acos(std::clamp(u.dot(w) / (nu * nw), -1.0, 1.0)) * 180.0 / std::numbers::pi);
  }
  return worst;
}

// Separating-axis test of a tet (index space) against the box centre +- h: box axes, face
// normals and edge x axis directions.
bool tetMeetsBox(const Tet& q, const Vec3d& centre, double h) {
  std::vector<Vec3d> axes = {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1)};
  constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (const auto& f : kFaces) axes.push_back(cross(q[f[1]] - q[f[0]], q[f[2]] - q[f[0]]));
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      for (int a = 0; a < 3; ++a) axes.push_back(cross(q[j] - q[i], axes[a]));
    }
  }
  for (const Vec3d& ax : axes) {
    const double r = h * (std::abs(ax[0]) + std::abs(ax[1]) + std::abs(ax[2]));
    if (r == 0.0) continue;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const Vec3d& v : q) {
      const double s = (v - centre).dot(ax);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    if (lo > r || hi < -r) return false;
  }
  return true;
}

// Point in tet (closed, with a small tolerance), by the signs of the 4 sub-volumes.
bool tetHolds(const Tet& q, const Vec3d& c) {
  auto vol = [](const Vec3d& a, const Vec3d& b, const Vec3d& d, const Vec3d& e) {
    return (b - a).dot(cross(d - a, e - a));
  };
  const double v = vol(q[0], q[1], q[2], q[3]);
  if (v == 0.0) return false;
  const double s[4] = {vol(c, q[1], q[2], q[3]) / v, vol(q[0], c, q[2], q[3]) / v,
                       vol(q[0], q[1], c, q[3]) / v, vol(q[0], q[1], q[2], c) / v};
  return s[0] >= -1e-9 && s[1] >= -1e-9 && s[2] >= -1e-9 && s[3] >= -1e-9;
}

// True when some kept voxel's box (half-width h voxels; h = 0: its centre) meets the tet given in
// index space.
bool mayHoldBone(const Tet& q, const LabelMap& labels, double h) {
  std::array<long, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    double mn = HUGE_VAL, mx = -HUGE_VAL;
    for (const Vec3d& v : q) {
      mn = std::min(mn, v[a]);
      mx = std::max(mx, v[a]);
    }
    lo[a] = std::max(0L, static_cast<long>(std::floor(mn - h)));
    hi[a] = std::min(static_cast<long>(labels.size[a]) - 1, static_cast<long>(std::ceil(mx + h)));
  }
  for (long z = lo[2]; z <= hi[2]; ++z)
    for (long y = lo[1]; y <= hi[1]; ++y)
      for (long x = lo[0]; x <= hi[0]; ++x) {
        if (labels.labels[labels.index(static_cast<std::size_t>(x), static_cast<std::size_t>(y),
                                       static_cast<std::size_t>(z))] == 0)
          continue;
        const Vec3d c{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
        if (h > 0 ? tetMeetsBox(q, c, h) : tetHolds(q, c)) return true;
      }
  return false;
}

}  // namespace

core::TetMesh peelBadRoots(const core::TetMesh& mesh, const LabelMap& labels,
                           const core::CarveField& field, core::CarveRule rule,
                           double minDihedralDeg, double maxRadiusEdge, bool keepCarve,
                           std::size_t& peeled) {
  const std::size_t n = mesh.numTets();
  // Face neighbours through sorted vertex triples.
  std::vector<std::tuple<std::array<std::uint32_t, 3>, std::uint32_t, int>> faces;
  faces.reserve(4 * n);
  for (std::size_t t = 0; t < n; ++t) {
    for (int f = 0; f < 4; ++f) {
      std::array<std::uint32_t, 3> k{};
      for (int i = 0, j = 0; i < 4; ++i) {
        if (i != f) k[j++] = mesh.tets[t][i];
      }
      std::sort(k.begin(), k.end());
      faces.emplace_back(k, static_cast<std::uint32_t>(t), f);
    }
  }
  std::sort(faces.begin(), faces.end());
  std::vector<std::array<std::uint32_t, 4>> nb(
      n, {core::kNoTet, core::kNoTet, core::kNoTet, core::kNoTet});
  for (std::size_t i = 0; i + 1 < faces.size(); ++i) {
    if (std::get<0>(faces[i]) != std::get<0>(faces[i + 1])) continue;
    nb[std::get<1>(faces[i])][std::get<2>(faces[i])] = std::get<1>(faces[i + 1]);
    nb[std::get<1>(faces[i + 1])][std::get<2>(faces[i + 1])] = std::get<1>(faces[i]);
  }
  // The bad tets that no bone reaches (nearest voxel: its box; trilinear: the 8 voxels around),
  // or, without keepCarve, that hold no kept voxel centre.
  const double h = !keepCarve ? 0.0 : rule == core::CarveRule::kNearestVoxel ? 0.5 : 1.0;
  std::vector<std::uint32_t> candidates;
  for (std::size_t t = 0; t < n; ++t) {
    Tet p, q;
    for (int k = 0; k < 4; ++k) {
      const core::Vec3 v = mesh.point(mesh.tets[t][k]);
      p[k] = Vec3d(v[0], v[1], v[2]);
      const core::Vec3 i = field.toIndex(v);
      q[k] = Vec3d(i[0], i[1], i[2]);
    }
    if (minDihedral(p) >= minDihedralDeg && radiusEdge(p) <= maxRadiusEdge) continue;
    if (!mayHoldBone(q, labels, h)) candidates.push_back(static_cast<std::uint32_t>(t));
  }
  // Peel: a candidate goes once one of its faces is on the boundary; repeat until none goes.
  std::vector<std::uint8_t> gone(n, 0);
  peeled = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (const std::uint32_t t : candidates) {
      if (gone[t]) continue;
      for (int f = 0; f < 4; ++f) {
        if (nb[t][f] == core::kNoTet || gone[nb[t][f]]) {
          gone[t] = 1;
          ++peeled;
          changed = true;
          break;
        }
      }
    }
  }
  if (peeled == 0) return mesh;
  std::vector<std::uint8_t> keep(n);
  for (std::size_t t = 0; t < n; ++t) keep[t] = gone[t] ? 0 : 1;
  return keptTets(mesh, keep);
}

}  // namespace tetdrill::io
