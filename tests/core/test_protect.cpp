// SPDX-License-Identifier: AGPL-3.0-or-later
// Safe planning (`--protect`, issue 12): after drilling with a Protection, no removed sub-tet has
// a point within the margin of a protected structure, while drilling elsewhere proceeds as usual.
// Oracles: the removed sub-tets sampled densely (vertices and a barycentric lattice) against the
// exact analytic distance of the structure (a half-space, a cylinder) and against the field; a
// point-by-point comparison of the cavity with and without protection away from the margin; the
// bounds of Protection against brute-force sampling of the field.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "oracle_geometry.h"
#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/protection.h"

namespace tetdrill {
namespace {

using core::Vec3;
using Analytic = std::function<double(const Vec3&)>;

// A field on an axis-aligned grid over [lo, hi] holding `d` at the samples.
std::shared_ptr<const core::DistanceField> gridField(const Analytic& d, const Vec3& lo,
                                                     const Vec3& hi, double h) {
  core::FieldGrid g;
  for (int a = 0; a < 3; ++a)
    g.size[a] = static_cast<std::size_t>(std::ceil((hi[a] - lo[a]) / h)) + 1;
  g.spacing = {h, h, h};
  g.origin = lo;
  std::vector<float> v(g.size[0] * g.size[1] * g.size[2]);
  for (std::size_t k = 0; k < g.size[2]; ++k)
    for (std::size_t j = 0; j < g.size[1]; ++j)
      for (std::size_t i = 0; i < g.size[0]; ++i)
        v[i + g.size[0] * (j + g.size[1] * k)] =
            static_cast<float>(d({lo[0] + h * i, lo[1] + h * j, lo[2] + h * k}));
  return std::make_shared<const core::DistanceField>(g, std::move(v));
}

// The structure below the plane z = -2 (signed distance z + 2).
double planeDistance(const Vec3& p) { return p[2] + 2.0; }
// A cylinder of radius 1 along x through (y, z) = (0.5, -2.5).
double cylinderDistance(const Vec3& p) { return std::hypot(p[1] - 0.5, p[2] + 2.5) - 1.0; }

constexpr double kMargin = 1.0;
constexpr int kDMax = 3;

core::TetMesh boneBlock() {
  return oracle::makeJitteredKuhnMesh(5, 5, 5, 2.0, {-5, -5, -5}, 0.2, 12);
}

// A stroke down through the margin into the structure, in 0.4 mm steps, then a sideways pass.
std::vector<core::Capsule> strokes() {
  std::vector<core::Capsule> out;
  const Vec3 a{0.3, 0.2, 6.0}, b{-0.2, 0.4, -4.5}, c{2.5, 1.0, -3.0};
  auto line = [&](const Vec3& from, const Vec3& to) {
    const int n = static_cast<int>(std::ceil(oracle::norm(oracle::sub(to, from)) / 0.4));
    for (int k = 0; k < n; ++k)
      out.push_back(
          {oracle::lerp(from, to, double(k) / n), oracle::lerp(from, to, double(k + 1) / n), 1.5});
  };
  line(a, b);
  line(b, c);
  return out;
}

core::Structure structure(const std::string& name, const Analytic& d) {
  core::Structure s;
  s.name = name;
  s.marginMm = kMargin;
  s.field = gridField(d, {-6, -6, -7}, {6, 6, 6}, 0.25);
  return s;
}

struct DrillRun {
  core::HierarchicalMesh mesh;
  core::SubTetMesh removed;
  core::SubTetMesh remaining;
  std::uint64_t protectedLeaves = 0;
};

DrillRun drill(std::shared_ptr<const core::Protection> protection, bool budget = false,
               bool incremental = true) {
  core::ErosionParams params;
  params.dMax = kDMax;
  params.incremental = incremental;
  DrillRun run{core::HierarchicalMesh(boneBlock(), params), {}, {}, 0};
  run.mesh.setProtection(std::move(protection));
  for (const core::Capsule& c : strokes()) {
    core::StepResult r;
    if (budget) {
      core::ErosionBudget b;
      b.energyJ = 1e9;
      r = run.mesh.erode(c, b);
    } else {
      r = run.mesh.erode(c);
    }
    run.protectedLeaves += r.protectedLeaves;
  }
  run.removed = run.mesh.removedSubTets();
  run.remaining = run.mesh.remainingSubTets();
  return run;
}

std::array<Vec3, 4> corners(const core::SubTetMesh& m, std::size_t t) {
  std::array<Vec3, 4> p;
  for (int k = 0; k < 4; ++k) {
    const std::size_t i = 3 * std::size_t{m.tets[t][k]};
    p[k] = {m.points[i], m.points[i + 1], m.points[i + 2]};
  }
  return p;
}

// Smallest value of f over the vertices and a barycentric lattice of order 6 (84 points) of t.
double densestMinimum(const std::array<Vec3, 4>& p, const Analytic& f) {
  double m = std::numeric_limits<double>::infinity();
  constexpr int n = 6;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j)
      for (int k = 0; i + j + k <= n; ++k) {
        const int l = n - i - j - k;
        Vec3 x{0, 0, 0};
        for (int d = 0; d < 3; ++d)
          x[d] = (i * p[0][d] + j * p[1][d] + k * p[2][d] + l * p[3][d]) / n;
        m = std::min(m, f(x));
      }
  return m;
}

// The smallest analytic distance over the removed sub-tets (dense sampling).
double closestRemoved(const core::SubTetMesh& removed, const Analytic& d) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < removed.tets.size(); ++t)
    m = std::min(m, densestMinimum(corners(removed, t), d));
  return m;
}

// The largest edge of the deepest sub-tets (the leaf size).
double largestEdge(const core::SubTetMesh& m) {
  double e = 0.0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    if (m.depth[t] != kDMax) continue;
    const auto p = corners(m, t);
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) e = std::max(e, oracle::norm(oracle::sub(p[a], p[b])));
  }
  return e;
}

void expectOutsideMargin(const DrillRun& run, const core::Structure& s, const Analytic& exact,
                         double exactTolerance) {
  ASSERT_GT(run.removed.tets.size(), 0u);
  std::size_t bad = 0, badField = 0;
  for (std::size_t t = 0; t < run.removed.tets.size(); ++t) {
    const auto p = corners(run.removed, t);
    if (densestMinimum(p, exact) < kMargin - exactTolerance) ++bad;
    if (densestMinimum(p, [&](const Vec3& x) { return s.field->distance(x); }) < kMargin)
      ++badField;
  }
  EXPECT_EQ(bad, 0u) << "removed sub-tets within the analytic margin of " << s.name;
  EXPECT_EQ(badField, 0u) << "removed sub-tets within the field's margin of " << s.name;
}

TEST(Protect, PlaneNoRemovedSubTetWithinTheMarginAndTheCutReachesIt) {
  const core::Structure plane = structure("plane", planeDistance);
  const DrillRun open = drill(nullptr);
  const DrillRun safe = drill(std::make_shared<const core::Protection>(std::vector{plane}));
  // Positive control: the same path without protection cuts into the margin and the structure.
  EXPECT_LT(closestRemoved(open.removed, planeDistance), 0.0);
  EXPECT_EQ(open.protectedLeaves, 0u);
  expectOutsideMargin(safe, plane, planeDistance, 1e-9);
  EXPECT_GT(safe.protectedLeaves, 0u);
  // The removed leaves are the cavity: their volume is what was removed.
  const double removed = safe.mesh.initialVolumeMm3() - safe.mesh.remainingVolumeMm3();
  EXPECT_NEAR(oracle::sumOfSubTetVolumes(safe.removed), removed, 1e-9 * removed);
  EXPECT_GT(removed, 10.0);
  EXPECT_LT(removed, open.mesh.initialVolumeMm3() - open.mesh.remainingVolumeMm3());
  // The cut stops close to the margin: within 2 leaf sizes.
  const double leaf = largestEdge(safe.removed);
  EXPECT_GT(leaf, 0.2);
  EXPECT_LT(leaf, 0.6);
  const double closest = closestRemoved(safe.removed, planeDistance);
  std::cout << "[ protect ] closest removed point " << closest - kMargin
            << " mm beyond the margin, leaf " << leaf << " mm\n";
  EXPECT_GE(closest, kMargin);
  EXPECT_LE(closest, kMargin + 2.0 * leaf) << "leaf " << leaf;
  // The volume within the margin: none with protection, some without (Protection's estimate
  // against the protected run's oracle above, and against the exact slab volume of the control).
  core::Protection pr({plane});
  EXPECT_EQ(core::volumeWithinMarginMm3(pr, 0, safe.removed.points, safe.removed.tets), 0.0);
  EXPECT_GT(core::volumeWithinMarginMm3(pr, 0, open.removed.points, open.removed.tets), 1.0);
}

TEST(Protect, AwayFromTheMarginTheCavityIsTheUnprotectedOne) {
  const core::Structure plane = structure("plane", planeDistance);
  const DrillRun open = drill(nullptr);
  const DrillRun safe = drill(std::make_shared<const core::Protection>(std::vector{plane}));
  const double band = kMargin + 2.0 * largestEdge(open.removed);
  const oracle::SubTetIndex a(open.removed), b(safe.removed);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.9, 4.9);
  int compared = 0, inCavity = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    if (planeDistance(p) < band) continue;
    // (Random points fall on a face shared by a removed and a kept leaf with probability 0.)
    const bool ia = !a.containing(p, 1e-9).empty(), ib = !b.containing(p, 1e-9).empty();
    EXPECT_EQ(ia, ib) << p[0] << "," << p[1] << "," << p[2];
    ++compared;
    inCavity += ia;
  }
  EXPECT_GT(compared, 5000);
  EXPECT_GT(inCavity, 50);
}

TEST(Protect, CylinderAndBudgetStepsKeepTheMargin) {
  const core::Structure cyl = structure("cylinder", cylinderDistance);
  const DrillRun open = drill(nullptr, true);
  EXPECT_LT(closestRemoved(open.removed, cylinderDistance), 0.5);
  const DrillRun safe = drill(std::make_shared<const core::Protection>(std::vector{cyl}), true);
  // The grid's trilinear interpolant of a cylinder's distance lies above the exact distance by
  // at most h^2 / (8 r) per axis (0.25 mm grid, r >= 1 mm outside the cylinder): 0.01 mm.
  expectOutsideMargin(safe, cyl, cylinderDistance, 0.01);
  EXPECT_GT(safe.mesh.initialVolumeMm3() - safe.mesh.remainingVolumeMm3(), 10.0);
}

TEST(Protect, TwoStructuresAndIncrementalIsTheReference) {
  const core::Structure plane = structure("plane", planeDistance);
  const core::Structure cyl = structure("cylinder", cylinderDistance);
  auto pr = std::make_shared<const core::Protection>(std::vector{cyl, plane});
  const DrillRun inc = drill(pr, false, true);
  const DrillRun ref = drill(pr, false, false);
  std::ostringstream x, y;
  inc.mesh.save(x);
  ref.mesh.save(y);
  EXPECT_EQ(x.str(), y.str()) << "incremental erosion changed the protected result";
  expectOutsideMargin(inc, plane, planeDistance, 1e-9);
  expectOutsideMargin(inc, cyl, cylinderDistance, 0.01);
}

TEST(Protect, FragmentRemovalKeepsProtectedChips) {
  const core::Structure plane = structure("plane", planeDistance);
  DrillRun safe = drill(std::make_shared<const core::Protection>(std::vector{plane}));
  // Every fragment is "small": only those with no leaf near the margin may go.
  core::StepResult chips;
  safe.mesh.fragments(1e9, &chips);
  const core::SubTetMesh removed = safe.mesh.removedSubTets();
  std::size_t bad = 0;
  for (std::size_t t = 0; t < removed.tets.size(); ++t)
    bad += densestMinimum(corners(removed, t), planeDistance) < kMargin;
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(safe.mesh.remainingVolumeMm3(), 0.0);
}

TEST(Protect, BoundsHoldOverRandomTets) {
  const core::Structure cyl = structure("cylinder", cylinderDistance);
  const core::Protection pr({cyl});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-6.5, 6.5), s(0.05, 3.0), o(-1, 1);
  int tested = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    const double size = s(rng);
    std::array<Vec3, 4> p;
    for (auto& q : p) q = {c[0] + size * o(rng), c[1] + size * o(rng), c[2] + size * o(rng)};
    const Analytic field = [&](const Vec3& x) { return cyl.field->distance(x); };
    const double lo = pr.fieldLowerBound(0, p);
    const double mn = densestMinimum(p, field);
    const double mx = -densestMinimum(p, [&](const Vec3& x) { return -field(x); });
    EXPECT_LE(lo, mn + 1e-6);
    EXPECT_GE(pr.fieldUpperBound(0, p), mx - 1e-6);
    if (pr.isFree(p)) {
      EXPECT_GE(mn, kMargin);
    }
    tested += pr.isFree(p);
  }
  EXPECT_GT(tested, 100);
  EXPECT_GT(pr.lipschitz(0), 0.9);
  EXPECT_LT(pr.lipschitz(0), 1.8);
}

TEST(Protect, BoundsHoldOnARotatedAnisotropicGridAndOutsideIt) {
  // A sphere's distance (radius 2 at c) on a grid turned 30 degrees about z and 20 about x, with
  // spacings 0.3/0.5/0.7 mm; tets partly or wholly outside the grid's box.
  const Vec3 c{0.4, -0.3, 0.2};
  const Analytic sphere = [&](const Vec3& p) { return oracle::norm(oracle::sub(p, c)) - 2.0; };
  core::FieldGrid g;
  g.size = {30, 22, 16};
  g.spacing = {0.3, 0.5, 0.7};
  const double a = M_PI / 6, b = M_PI / 9;
  // Rz(a) * Rx(b): orthonormal columns.
  g.direction = {std::cos(a),
                 -std::sin(a) * std::cos(b),
                 std::sin(a) * std::sin(b),
                 std::sin(a),
                 std::cos(a) * std::cos(b),
                 -std::cos(a) * std::sin(b),
                 0,
                 std::sin(b),
                 std::cos(b)};
  g.origin = {-4, -5, -5};
  std::vector<float> v(g.size[0] * g.size[1] * g.size[2]);
  const core::DistanceField probe(g, std::vector<float>(v.size(), 0.f));
  for (std::size_t k = 0; k < g.size[2]; ++k)
    for (std::size_t j = 0; j < g.size[1]; ++j)
      for (std::size_t i = 0; i < g.size[0]; ++i)
        v[i + g.size[0] * (j + g.size[1] * k)] =
            static_cast<float>(sphere(probe.toPhysical({double(i), double(j), double(k)})));
  core::Structure s;
  s.name = "sphere";
  s.marginMm = kMargin;
  s.field = std::make_shared<const core::DistanceField>(g, std::move(v));
  const core::Protection pr({s});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-9, 9), sz(0.05, 4.0), o(-1, 1);
  const Analytic field = [&](const Vec3& x) { return s.field->distance(x); };
  int freeCount = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 q{u(rng), u(rng), u(rng)};
    const double size = sz(rng);
    std::array<Vec3, 4> p;
    for (auto& x : p) x = {q[0] + size * o(rng), q[1] + size * o(rng), q[2] + size * o(rng)};
    const double mn = densestMinimum(p, field);
    const double mx = -densestMinimum(p, [&](const Vec3& x) { return -field(x); });
    EXPECT_LE(pr.fieldLowerBound(0, p), mn + 1e-6) << n;
    EXPECT_GE(pr.fieldUpperBound(0, p), mx - 1e-6) << n;
    if (pr.isFree(p)) {
      ++freeCount;
      EXPECT_GE(mn, kMargin) << n;
    }
  }
  EXPECT_GT(freeCount, 1000);
}

TEST(Protect, RejectsAStructureWithoutField) {
  core::Structure s;
  s.name = "x";
  EXPECT_THROW(core::Protection({s}), tetdrill::InputError);
}

}  // namespace
}  // namespace tetdrill
