// SPDX-License-Identifier: AGPL-3.0-or-later
// DistanceField and StructureMonitor against analytic distances (spheres, a cylinder) and a
// brute-force minimum along the burr's path.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/structure_monitor.h"

namespace tetdrill::core {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// A grid rotated 30 degrees about z, anisotropic spacing, holding the exact signed distance to
// a sphere (centre c, radius r).
std::shared_ptr<DistanceField> sphereField(const Vec3& c, double r, std::array<std::size_t, 3> n,
                                           std::array<double, 3> spacing, const Vec3& centre) {
  FieldGrid g;
  g.size = n;
  g.spacing = spacing;
  const double a = M_PI / 6;
  g.direction = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  // The box's centre at `centre`.
  for (int row = 0; row < 3; ++row) {
    g.origin[row] = centre[row];
    for (int k = 0; k < 3; ++k) {
      g.origin[row] -= g.direction[3 * row + k] * spacing[k] * static_cast<double>(n[k] - 1) / 2;
    }
  }
  std::vector<float> v(n[0] * n[1] * n[2]);
  DistanceField probe(g, std::vector<float>(v.size(), 0.f));
  for (std::size_t k = 0; k < n[2]; ++k)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t i = 0; i < n[0]; ++i) {
        const Vec3 p = probe.toPhysical({double(i), double(j), double(k)});
        v[i + n[0] * (j + n[1] * k)] = static_cast<float>(norm(sub(p, c)) - r);
      }
  return std::make_shared<DistanceField>(g, std::move(v));
}

TEST(DistanceField, IndexAndPhysicalAreInverse) {
  auto f = sphereField({0, 0, 0}, 3, {10, 12, 14}, {0.5, 0.7, 0.9}, {0, 0, 0});
  const Vec3 p{1.3, -2.1, 0.7};
  const Vec3 q = f->toPhysical(f->toIndex(p));
  EXPECT_NEAR(norm(sub(p, q)), 0.0, 1e-12);
}

TEST(DistanceField, TrilinearMatchesTheSphereWithinInterpolationError) {
  const Vec3 c{0.2, -0.3, 0.1};
  auto f = sphereField(c, 4.0, {60, 60, 50}, {0.3, 0.3, 0.4}, {0, 0, 0});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int t = 0; t < 2000; ++t) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    // Away from the centre, where the sphere's distance has its cone point.
    if (norm(sub(p, c)) < 1.0) continue;
    const double exact = norm(sub(p, c)) - 4.0;
    const DistanceSample s = f->sample(p);
    // Trilinear error of a 1-Lipschitz field is below a voxel's half-diagonal; far less here.
    EXPECT_NEAR(s.distanceMm, exact, 0.05) << p[0] << "," << p[1] << "," << p[2];
    if (norm(sub(p, c)) > 2.0) {  // the interpolant's gradient bends near the cone point
      const Vec3 g = s.gradient;
      const Vec3 e = sub(p, c);
      const double cosine = (g[0] * e[0] + g[1] * e[1] + g[2] * e[2]) / (norm(g) * norm(e));
      EXPECT_GT(cosine, 0.99);
      EXPECT_NEAR(norm(g), 1.0, 0.1);
    }
  }
}

TEST(DistanceField, OutsideTheBoxIsAnUpperBound) {
  const Vec3 c{0, 0, 0};
  auto f = sphereField(c, 2.0, {20, 20, 20}, {0.5, 0.5, 0.5}, {0, 0, 0});
  for (const Vec3& p : {Vec3{30, 0, 0}, Vec3{-20, 15, 3}, Vec3{0, 0, -40}}) {
    const double exact = norm(p) - 2.0;
    const double d = f->distance(p);
    EXPECT_GE(d, exact - 0.05);
    EXPECT_LT(d, exact + 25.0);
  }
}

TEST(DistanceField, RejectsBadInput) {
  FieldGrid g;
  g.size = {2, 2, 2};
  EXPECT_THROW(DistanceField(g, std::vector<float>(7)), InputError);
  g.spacing = {1, 0, 1};
  EXPECT_THROW(DistanceField(g, std::vector<float>(8)), InputError);
  g.spacing = {1, 1, 1};
  g.direction = {1, 0, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_THROW(DistanceField(g, std::vector<float>(8)), InputError);
}

// Brute force: the burr-surface distance along a capsule, densely sampled and exact.
double bruteCapsule(const Vec3& c, double r, const Capsule& cap) {
  double best = 1e300;
  for (int k = 0; k <= 20000; ++k) {
    const double s = k / 20000.0;
    const Vec3 x{cap.a[0] + s * (cap.b[0] - cap.a[0]), cap.a[1] + s * (cap.b[1] - cap.a[1]),
                 cap.a[2] + s * (cap.b[2] - cap.a[2])};
    best = std::min(best, norm(sub(x, c)) - r - cap.radius);
  }
  return best;
}

TEST(BurrDistance, CapsuleMinimumMatchesBruteForce) {
  const Vec3 c{1, 2, -1};
  auto f = sphereField(c, 3.0, {80, 80, 80}, {0.25, 0.25, 0.25}, {1, 2, -1});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-7, 7);
  for (int t = 0; t < 300; ++t) {
    const Capsule cap{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.8};
    const BurrDistance d = burrDistance(*f, cap);
    EXPECT_NEAR(d.distanceMm, bruteCapsule(c, 3.0, cap), 0.03);
    // The closest point lies on the sphere.
    if (d.distanceMm + cap.radius > 0.5) {
      EXPECT_NEAR(norm(sub(d.closestPoint, c)), 3.0, 0.05);
    }
  }
}

TEST(StructureMonitor, EventsInOrderOnAStraightApproach) {
  Structure s;
  s.name = "nerve";
  s.label = 7;
  s.marginMm = 1.0;
  s.field = sphereField({0, 0, 0}, 2.0, {60, 60, 60}, {0.2, 0.2, 0.2}, {0, 0, 0});
  StructureMonitor m({s});
  // Burr radius 0.5 moving from x = 5.55 to x = 1.55 in 0.1 mm steps, then back out again.
  // Burr distance = x - 2.5: approaching below 2, inside below 1, touching at <= 0.
  std::vector<double> xs;
  for (int k = 0; k <= 40; ++k) xs.push_back(5.55 - 0.1 * k);
  for (int k = 1; k <= 40; ++k) xs.push_back(1.55 + 0.1 * k);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const Vec3 p{xs[i], 0, 0};
    m.observe(i, {p, p, 0.5});
  }
  const auto& e = m.events();
  ASSERT_EQ(e.size(), 6u);
  const WarningLevel want[] = {WarningLevel::Approaching, WarningLevel::InsideMargin,
                               WarningLevel::Touching,    WarningLevel::InsideMargin,
                               WarningLevel::Approaching, WarningLevel::Clear};
  for (std::size_t i = 0; i < e.size(); ++i) {
    EXPECT_EQ(e[i].level, want[i]) << i;
    if (i > 0) {
      EXPECT_GT(e[i].step, e[i - 1].step);
    }
  }
  // The first step with x - 2.5 < 2 is x = 4.45 (step 11); < 1: x = 3.45 (step 21); <= 0: x =
  // 2.45 (step 31).
  EXPECT_EQ(e[0].step, 11u);
  EXPECT_EQ(e[1].step, 21u);
  EXPECT_EQ(e[2].step, 31u);
  EXPECT_NEAR(e[2].distanceMm, -0.05, 0.03);
  EXPECT_NEAR(m.closest()[0].distanceMm, -0.95, 0.03);
  EXPECT_EQ(m.closest()[0].step, 40u);
}

TEST(StructureMonitor, ClassifyAndSelfCheck) {
  EXPECT_EQ(classifyDistance(2.5, 1.0), WarningLevel::Clear);
  EXPECT_EQ(classifyDistance(1.5, 1.0), WarningLevel::Approaching);
  EXPECT_EQ(classifyDistance(0.5, 1.0), WarningLevel::InsideMargin);
  EXPECT_EQ(classifyDistance(0.0, 1.0), WarningLevel::Touching);
  Structure s;
  s.name = "x";
  EXPECT_THROW(StructureMonitor({s}), InputError);
  s.field = sphereField({0, 0, 0}, 1.0, {4, 4, 4}, {1, 1, 1}, {0, 0, 0});
  s.marginMm = 0.0;
  EXPECT_THROW(StructureMonitor({s}), InputError);
}

}  // namespace
}  // namespace tetdrill::core
