// SPDX-License-Identifier: AGPL-3.0-or-later
// Smooth cut surfaces (issue 16) on a real bone: a plunge into the headsq CT mesh meets the area
// bound against its exact swept surface, the capsule's boundary inside the bone, measured by a
// slow oracle (uniform random points on the capsule's boundary, each tested against every root
// tet near the capsule).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "../core/smooth_surface_checks.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/segmentation.h"

namespace fs = std::filesystem;
using namespace tetdrill;

namespace {

core::Vec3 pt(const core::SurfaceMesh& s, std::uint32_t i) {
  return {s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
}

bool inTet(const core::TetMesh& m, std::uint32_t t, const core::Vec3& p) {
  const auto& v = m.tets[t];
  const core::Vec3 a = m.point(v[0]), b = m.point(v[1]), c = m.point(v[2]), d = m.point(v[3]);
  const double vol = core::signedVolume(a, b, c, d);
  const double w[4] = {core::signedVolume(p, b, c, d), core::signedVolume(a, p, c, d),
                       core::signedVolume(a, b, p, d), core::signedVolume(a, b, c, p)};
  for (const double x : w) {
    if (x * vol < 0) return false;
  }
  return true;
}

}  // namespace

TEST(SmoothSurfaceHeadsq, PlungeMeetsTheAreaBound) {
  io::LoadOptions o;
  o.huOffset = -1024.0;  // as `tetdrill mesh headsq_itk.mhd --hu-offset -1024`
  const io::CtVolume ct =
      io::loadCt(fs::path(TETDRILL_SHARED_DATA) / "ct/headsq-quarter/headsq_itk.mhd", o);
  const io::MeshingResult meshed = io::meshBone(ct, io::segmentBone(ct));
  const core::TetMesh& roots = meshed.mesh;
  ASSERT_GT(roots.numTets(), 1000u);
  // The plunge: straight down (-z) into the top of the bone at the centre of its box, a 2 mm burr
  // from 3 mm above the highest point to 7 mm below it.
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < roots.numPoints(); ++i) {
    const core::Vec3 p = roots.point(static_cast<std::uint32_t>(i));
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  // The highest bone point near the centre line.
  double top = lo[2];
  for (std::size_t i = 0; i < roots.numPoints(); ++i) {
    const core::Vec3 p = roots.point(static_cast<std::uint32_t>(i));
    if (std::hypot(p[0] - cx, p[1] - cy) < 4.0) top = std::max(top, p[2]);
  }
  const double r = 2.0;
  std::vector<core::Capsule> caps;
  for (int i = 0; i < 10; ++i) {
    caps.push_back({{cx, cy, top + 3.0 - i}, {cx, cy, top + 2.0 - i}, r});
  }
  core::ErosionParams params;
  params.dMax = 5;
  core::HierarchicalMesh hm(roots, params);
  for (const auto& c : caps) hm.erode(c);
  ASSERT_LT(hm.remainingVolumeMm3(), hm.initialVolumeMm3());
  core::SmoothSurfaceStats st;
  const core::SurfaceMesh smooth = core::smoothSurface(hm, hm.visibleSurface(), caps, {}, &st);
  // What a slicer checks: closed, manifold, oriented, no crossing or touching pair (brute force).
  EXPECT_TRUE(smooth_checks::closedManifoldOriented(smooth));
  const smooth_checks::PairCounts bad = smooth_checks::badPairs(smooth);
  std::printf(
      "headsq plunge: %zu crossing, %zu touching pairs; separation moved %zu vertices for "
      "%zu offending pairs\n",
      bad.crossing, bad.touching, st.relaxedVertices, st.offendingBefore);
  EXPECT_EQ(bad.crossing, 0u);
  EXPECT_EQ(bad.touching, 0u);
  EXPECT_EQ(st.offendingAtEnd, 0u);
  const double remaining = hm.remainingVolumeMm3();
  EXPECT_NEAR(smooth_checks::enclosedVolume(smooth), remaining, 0.005 * remaining);

  // Oracle: the swept region is one capsule (collinear, same radius).
  const core::Capsule swept{caps.front().a, caps.back().b, r};
  const double len = core::dist(swept.a, swept.b);
  const double capsuleArea = 2.0 * std::numbers::pi * r * len + 4.0 * std::numbers::pi * r * r;
  std::vector<std::uint32_t> near;
  for (std::uint32_t t = 0; t < roots.numTets(); ++t) {
    bool apart = false;
    for (int d = 0; d < 3 && !apart; ++d) {
      double a = 1e300, b = -1e300;
      for (const auto v : roots.tets[t]) {
        a = std::min(a, roots.point(v)[d]);
        b = std::max(b, roots.point(v)[d]);
      }
      apart = b < std::min(swept.a[d], swept.b[d]) - r - 0.1 ||
              a > std::max(swept.a[d], swept.b[d]) + r + 0.1;
    }
    if (!apart) near.push_back(t);
  }
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int samples = 160000;
  int inside = 0;
  for (int n = 0; n < samples; ++n) {
    // Uniform on the capsule's boundary: the cylinder or the two half spheres by area.
    core::Vec3 p{};
    const double cyl = 2.0 * std::numbers::pi * r * len;
    const double phi = 2.0 * std::numbers::pi * u(rng);
    if (u(rng) * capsuleArea < cyl) {
      p = {cx + r * std::cos(phi), cy + r * std::sin(phi), swept.b[2] + len * u(rng)};
    } else {
      const double z = 2.0 * u(rng) - 1.0, s = std::sqrt(1.0 - z * z);
      const core::Vec3& c = z > 0 ? swept.a : swept.b;  // a is the top
      p = {c[0] + r * s * std::cos(phi), c[1] + r * s * std::sin(phi), c[2] + r * z};
    }
    for (const std::uint32_t t : near) {
      if (inTet(roots, t, p)) {
        ++inside;
        break;
      }
    }
  }
  const double want = capsuleArea * inside / samples;
  ASSERT_GT(want, 10.0);  // the plunge went into bone
  // The cut: triangles not lying in a boundary face plane of their root.
  const core::Adjacency& adj = hm.adjacency();
  auto cutArea = [&](const core::SurfaceMesh& surface) {
    double area = 0.0;
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const auto& tr = surface.triangles[t];
      const std::uint32_t root = surface.rootId[t];
      bool original = false;
      for (int f = 0; f < 4 && !original; ++f) {
        if (adj.faces[root][f].tet != core::kNoTet) continue;
        std::array<core::Vec3, 3> q{};
        int k = 0;
        for (int j = 0; j < 4; ++j) {
          if (j != f) q[k++] = roots.point(roots.tets[root][j]);
        }
        const core::Vec3 n = core::cross(core::sub(q[1], q[0]), core::sub(q[2], q[0]));
        const double nn = core::norm(n);
        bool all = true;
        for (const std::uint32_t v : tr) {
          all = all && std::abs(core::dot(core::sub(pt(surface, v), q[0]), n)) <= 1e-7 * nn;
        }
        original = all;
      }
      if (original) continue;
      const core::Vec3 a = pt(surface, tr[0]), b = pt(surface, tr[1]), c = pt(surface, tr[2]);
      area += 0.5 * core::norm(core::cross(core::sub(b, a), core::sub(c, a)));
    }
    return area;
  };
  const double cut = cutArea(smooth);
  const double exactCut = cutArea(hm.visibleSurface());
  std::printf(
      "headsq plunge: %zu tets, swept area in the bone %.2f mm^2 (%d of %d samples), "
      "exact cut %.2f, smooth cut %.2f mm^2\n",
      static_cast<std::size_t>(roots.numTets()), want, inside, samples, exactCut, cut);
  RecordProperty("swept_area", std::to_string(want));
  RecordProperty("smooth_cut_area", std::to_string(cut));
  EXPECT_GT(exactCut, 1.2 * want);  // the staircase (the check can fail)
  EXPECT_NEAR(cut, want, 0.05 * want);
}
