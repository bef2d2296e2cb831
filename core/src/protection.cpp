// SPDX-License-Identifier: AGPL-3.0-or-later
// Conservative bounds of a structure's distance field over a tet (protection.h, `--protect`).
//
// Why the bounds hold. Inside the grid the field is the trilinear interpolant of the samples: at
// any point a convex combination of the 8 samples of its cell, so it is at least the smallest
// sample of every cell the point can fall in (those between floor and ceil of its continuous
// index on each axis). Over a tet, the cells of its index-space bounding box are enough. The
// interpolant's gradient along grid axis a is an interpolation of sample differences along a,
// so its length is bounded by the largest differences measured on the grid (mapped to mm through
// the inverse of direction * spacing); outside the grid the field is the value at the clamped
// point plus the distance to it, whose Lipschitz constant is one more.
#include "tetdrill/core/protection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tetdrill/core/error.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

namespace {

// Boxes of more samples than this fall back on the Lipschitz bound alone (big nodes far from a
// structure settle that way; near it the nodes are small).
constexpr std::size_t kMaxBoxSamples = 4096;

Vec3 centre(const std::array<Vec3, 4>& p) {
  return {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
          0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]),
          0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2])};
}

double reach(const std::array<Vec3, 4>& p, const Vec3& c) {
  double r2 = 0.0;
  for (const Vec3& q : p) r2 = std::max(r2, dist2(q, c));
  return std::sqrt(r2);
}

// Lipschitz constant of the field's trilinear interpolant inside its grid (mm/mm).
double gridLipschitz(const DistanceField& f) {
  const FieldGrid& g = f.grid();
  const auto& v = f.values();
  const std::size_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  std::array<double, 3> maxDiff{0, 0, 0};  // largest |sample difference| along each index axis
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const std::size_t at = i + nx * (j + ny * k);
        const double x = v[at];
        if (i + 1 < nx) maxDiff[0] = std::max(maxDiff[0], std::abs(v[at + 1] - x));
        if (j + 1 < ny) maxDiff[1] = std::max(maxDiff[1], std::abs(v[at + nx] - x));
        if (k + 1 < nz) maxDiff[2] = std::max(maxDiff[2], std::abs(v[at + nx * ny] - x));
      }
  // d field / d p_r = sum_a (d q_a / d p_r) * (d field / d q_a); column r of d q / d p is the
  // index of origin + e_r.
  double sum = 0.0;
  for (int r = 0; r < 3; ++r) {
    Vec3 e = g.origin;
    e[r] += 1.0;
    const Vec3 col = f.toIndex(e);
    double gr = 0.0;
    for (int a = 0; a < 3; ++a) gr += std::abs(col[a]) * maxDiff[a];
    sum += gr * gr;
  }
  return std::sqrt(sum);
}

// Smallest sample of the cells under the index-space bounding box of p; +inf when the box holds
// too many samples.
double boxMinimum(const DistanceField& f, const std::array<Vec3, 4>& p) {
  const FieldGrid& g = f.grid();
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const Vec3& q : p) {
    const Vec3 ijk = f.toIndex(q);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], ijk[a]);
      hi[a] = std::max(hi[a], ijk[a]);
    }
  }
  std::array<std::size_t, 3> i0{}, i1{};
  std::size_t count = 1;
  for (int a = 0; a < 3; ++a) {
    const double top = static_cast<double>(g.size[a] - 1);
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]))
      return -std::numeric_limits<double>::infinity();
    i0[a] = static_cast<std::size_t>(std::clamp(std::floor(lo[a]), 0.0, top));
    i1[a] = static_cast<std::size_t>(std::clamp(std::ceil(hi[a]), 0.0, top));
    count *= i1[a] - i0[a] + 1;
  }
  if (count > kMaxBoxSamples) return -std::numeric_limits<double>::infinity();
  const auto& v = f.values();
  const std::size_t nx = g.size[0], nxy = g.size[0] * g.size[1];
  float m = std::numeric_limits<float>::infinity();
  for (std::size_t k = i0[2]; k <= i1[2]; ++k)
    for (std::size_t j = i0[1]; j <= i1[1]; ++j)
      for (std::size_t i = i0[0]; i <= i1[0]; ++i) m = std::min(m, v[i + nx * j + nxy * k]);
  return m;
}

// |d q_a| / |d p| bound for each index axis a: the norm of row a of d q / d p (whose columns
// are the indices of origin + e_r).
std::array<double, 3> indexPerMm(const DistanceField& f) {
  std::array<double, 3> row2{0, 0, 0};
  for (int col = 0; col < 3; ++col) {
    Vec3 e = f.grid().origin;
    e[col] += 1.0;
    const Vec3 x = f.toIndex(e);
    for (int a = 0; a < 3; ++a) row2[a] += x[a] * x[a];
  }
  return {std::sqrt(row2[0]), std::sqrt(row2[1]), std::sqrt(row2[2])};
}

// Whether the ball (c, r) lies inside the grid's box, where the interpolant alone is the field.
bool ballInGrid(const DistanceField& f, const std::array<double, 3>& perMm, const Vec3& c,
                double r) {
  const Vec3 q = f.toIndex(c);
  for (int a = 0; a < 3; ++a) {
    const double d = perMm[a] * r;
    if (q[a] - d < 0.0 || q[a] + d > static_cast<double>(f.grid().size[a] - 1)) return false;
  }
  return true;
}

// A tolerance far above the rounding of node corners (the walk's midpoints and the output's
// barycentric points differ in the last bits).
double slack(const Vec3& c, double margin) {
  return 1e-9 * (1.0 + margin + std::abs(c[0]) + std::abs(c[1]) + std::abs(c[2]));
}

}  // namespace

Protection::Protection(std::vector<Structure> structures) : structures_(std::move(structures)) {
  for (const auto& s : structures_) {
    if (!s.field || s.field->empty()) {
      throw InputError("protect: structure '" + s.name + "' has no distance field");
    }
    if (!(s.marginMm > 0.0) || !std::isfinite(s.marginMm)) {
      throw InputError("protect: structure '" + s.name + "': the margin must be > 0 mm");
    }
    lipschitz_.push_back(gridLipschitz(*s.field));
    indexPerMm_.push_back(indexPerMm(*s.field));
  }
}

double Protection::fieldLowerBound(std::size_t s, const std::array<Vec3, 4>& p) const {
  const DistanceField& f = *structures_[s].field;
  const Vec3 c = centre(p);
  const double r = reach(p, c);
  const double lip = lipschitz_[s] + (ballInGrid(f, indexPerMm_[s], c, r) ? 0.0 : 1.0);
  return std::max(f.distance(c) - lip * r, boxMinimum(f, p));
}

double Protection::fieldUpperBound(std::size_t s, const std::array<Vec3, 4>& p) const {
  const DistanceField& f = *structures_[s].field;
  const Vec3 c = centre(p);
  const double r = reach(p, c);
  const double lip = lipschitz_[s] + (ballInGrid(f, indexPerMm_[s], c, r) ? 0.0 : 1.0);
  return f.distance(c) + lip * r;
}

int Protection::blockingStructure(const std::array<Vec3, 4>& p) const {
  const Vec3 c = centre(p);
  const double r = reach(p, c);
  for (std::size_t s = 0; s < structures_.size(); ++s) {
    const DistanceField& f = *structures_[s].field;
    const double need = structures_[s].marginMm + slack(c, structures_[s].marginMm);
    // The cheap bound first: most nodes are far from every structure.
    const double lip = lipschitz_[s] + (ballInGrid(f, indexPerMm_[s], c, r) ? 0.0 : 1.0);
    if (f.distance(c) - lip * r >= need) continue;
    if (boxMinimum(f, p) >= need) continue;
    return static_cast<int>(s);
  }
  return -1;
}

bool Protection::isFree(const std::array<Vec3, 4>& p) const { return blockingStructure(p) < 0; }

namespace {

double tetVolume(const std::array<Vec3, 4>& p) {
  return std::abs(dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0])))) / 6.0;
}

double within(const Protection& pr, std::size_t s, const std::array<Vec3, 4>& p, double vol,
              int depth) {
  const double margin = pr.structures()[s].marginMm;
  if (pr.fieldLowerBound(s, p) >= margin) return 0.0;
  if (pr.fieldUpperBound(s, p) < margin) return vol;
  if (depth <= 0) return pr.structures()[s].field->distance(centre(p)) < margin ? vol : 0.0;
  double sum = 0.0;
  for (int c = 0; c < 8; ++c) {
    std::array<Vec3, 4> q;
    for (int k = 0; k < 4; ++k) {
      const scheme::VertexPair v = scheme::kChildVertices[c][k];
      q[k] = mid(p[v.a], p[v.b]);
    }
    sum += within(pr, s, q, vol / 8.0, depth - 1);
  }
  return sum;
}

}  // namespace

double volumeWithinMarginMm3(const Protection& protection, std::size_t s,
                             const std::vector<double>& points,
                             const std::vector<std::array<std::uint32_t, 4>>& tets, int depth) {
  double sum = 0.0;
  for (const auto& t : tets) {
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) {
      const std::size_t i = 3 * std::size_t{t[k]};
      p[k] = {points[i], points[i + 1], points[i + 2]};
    }
    sum += within(protection, s, p, tetVolume(p), depth);
  }
  return sum;
}

}  // namespace tetdrill::core
